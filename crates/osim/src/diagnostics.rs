//! Non-fatal findings of the reader (unsupported or ignored components, replaced values).

/// How serious a [`Diagnostic`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Severity {
    /// The document was read, but something was ignored or replaced.
    Warning,
    /// Something is wrong; reserved for collectors that continue after errors.
    Error,
}

/// One finding of the reader, located by element path and line.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Warning or error.
    pub severity: Severity,
    /// Element path inside the document, e.g. `/OpenSimDocument/Model/ForceSet/objects/Millard2012EquilibriumMuscle[@name='x']`.
    pub element_path: String,
    /// 1-based line of the element (0 for built-in documents).
    pub line: u32,
    /// Human-readable message naming what was ignored or replaced.
    pub message: String,
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sev = match self.severity {
            Severity::Warning => "warning",
            Severity::Error => "error",
        };
        write!(f, "{sev}: line {}: {}: {}", self.line, self.element_path, self.message)
    }
}
