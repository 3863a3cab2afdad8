//! XML access helpers: element paths, lines, typed property values with located errors.

use roxmltree::{Document, Node};

use crate::diagnostics::{Diagnostic, Severity};
use crate::error::OsimError;

/// Result alias of the reader.
pub(crate) type Res<T> = Result<T, OsimError>;

/// Node alias.
pub(crate) type N<'a, 'i> = Node<'a, 'i>;

/// Admissible range of a physical parameter.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Bound {
    /// Any finite number.
    Finite,
    /// Finite and >= 0.
    NonNegative,
    /// Finite and > 0.
    Positive,
}

impl Bound {
    fn ok(self, v: f64) -> bool {
        match self {
            Bound::Finite => v.is_finite(),
            Bound::NonNegative => v.is_finite() && v >= 0.0,
            Bound::Positive => v.is_finite() && v > 0.0,
        }
    }
    fn describe(self) -> &'static str {
        match self {
            Bound::Finite => "a finite number",
            Bound::NonNegative => "a finite number >= 0",
            Bound::Positive => "a finite number > 0",
        }
    }
}

/// Reader context: the parsed document, its source name and version, collected warnings.
pub(crate) struct Ctx<'a, 'input> {
    pub doc: &'a Document<'input>,
    pub file: String,
    pub version: i32,
    pub diags: Vec<Diagnostic>,
}

/// First element child with this tag.
pub(crate) fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// First element child whose tag is one of `tags` (in the order of `tags`).
pub(crate) fn child_any<'a, 'i>(n: Node<'a, 'i>, tags: &[&str]) -> Option<Node<'a, 'i>> {
    tags.iter().find_map(|t| child(n, t))
}

/// Element children.
pub(crate) fn elements<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(|c| c.is_element())
}

/// Items of an OpenSim Set: the children of `<objects>`, or the direct children (old files).
pub(crate) fn set_items<'a, 'i>(set: Node<'a, 'i>) -> Vec<Node<'a, 'i>> {
    match child(set, "objects") {
        Some(o) => elements(o).collect(),
        None => elements(set).filter(|c| c.tag_name().name() != "groups").collect(),
    }
}

/// The `name` attribute, or "".
pub(crate) fn name_attr<'a>(n: Node<'a, '_>) -> &'a str {
    n.attribute("name").unwrap_or("")
}

/// Concatenated direct text of an element, trimmed.
pub(crate) fn text(n: Node) -> String {
    let mut s = String::new();
    for c in n.children() {
        if c.is_text() {
            if let Some(t) = c.text() {
                s.push_str(t);
            }
        }
    }
    s.trim().to_string()
}

fn parse_number(tok: &str) -> Option<f64> {
    match tok.parse::<f64>() {
        Ok(v) => Some(v),
        Err(_) => {
            // windows-style spellings written by old OpenSim builds
            let l = tok.to_ascii_lowercase();
            match l.as_str() {
                "1.#inf" | "+1.#inf" => Some(f64::INFINITY),
                "-1.#inf" => Some(f64::NEG_INFINITY),
                "-nan(ind)" | "nan(ind)" | "1.#qnan" | "-1.#ind" => Some(f64::NAN),
                _ => None,
            }
        }
    }
}

fn shorten(s: &str) -> String {
    if s.chars().count() > 60 {
        let t: String = s.chars().take(57).collect();
        format!("'{t}...'")
    } else {
        format!("'{s}'")
    }
}

impl<'a, 'input> Ctx<'a, 'input> {
    /// 1-based line of the start of a node.
    pub fn line(&self, n: Node) -> u32 {
        self.doc.text_pos_at(n.range().start).row
    }

    /// Element path like `/OpenSimDocument/Model/BodySet/objects/Body[@name='r_humerus']/mass`.
    pub fn path(&self, n: Node) -> String {
        let mut parts: Vec<String> = n
            .ancestors()
            .filter(|a| a.is_element())
            .map(|a| match a.attribute("name") {
                Some(nm) if !nm.is_empty() => format!("{}[@name='{}']", a.tag_name().name(), nm),
                _ => a.tag_name().name().to_string(),
            })
            .collect();
        parts.reverse();
        format!("/{}", parts.join("/"))
    }

    /// A `BadValue` error located at `n`.
    pub fn bad(&self, n: Node, expected: impl Into<String>, found: impl Into<String>) -> OsimError {
        OsimError::BadValue {
            file: self.file.clone(),
            line: self.line(n),
            element: self.path(n),
            expected: expected.into(),
            found: found.into(),
        }
    }

    /// A `BadValue` error for a missing child `tag` of `parent`.
    pub fn missing(&self, parent: Node, tag: &str, expected: impl Into<String>) -> OsimError {
        OsimError::BadValue {
            file: self.file.clone(),
            line: self.line(parent),
            element: format!("{}/{}", self.path(parent), tag),
            expected: expected.into(),
            found: "nothing (element missing)".into(),
        }
    }

    /// An `Unsupported` error located at `n`.
    pub fn unsupported(&self, n: Node, what: impl Into<String>) -> OsimError {
        OsimError::Unsupported { file: self.file.clone(), line: self.line(n), element: self.path(n), what: what.into() }
    }

    /// An `UnknownReference` error located at `n`.
    pub fn unknown(&self, n: Node, kind: &'static str, name: &str, hint: String) -> OsimError {
        OsimError::UnknownReference {
            file: self.file.clone(),
            line: self.line(n),
            element: self.path(n),
            kind,
            name: name.to_string(),
            hint,
        }
    }

    /// Record a warning at `n`.
    pub fn warn(&mut self, n: Node, message: impl Into<String>) {
        let d = Diagnostic {
            severity: Severity::Warning,
            element_path: self.path(n),
            line: self.line(n),
            message: message.into(),
        };
        self.diags.push(d);
    }

    /// Check a value against a bound, with a `NonPhysical` error at `n`.
    pub fn check(&self, n: Node, v: f64, bound: Bound, unit: &str) -> Res<f64> {
        if bound.ok(v) {
            Ok(v)
        } else {
            Err(OsimError::NonPhysical {
                file: self.file.clone(),
                line: self.line(n),
                element: self.path(n),
                expected: if unit.is_empty() {
                    bound.describe().to_string()
                } else {
                    format!("{} ({unit})", bound.describe())
                },
                found: format!("{v}"),
            })
        }
    }

    /// Parse all whitespace-separated numbers of an element.
    pub fn numbers(&self, n: Node) -> Res<Vec<f64>> {
        let t = text(n);
        let mut out = Vec::new();
        for tok in t.split_whitespace() {
            match parse_number(tok) {
                Some(v) => out.push(v),
                None => return Err(self.bad(n, "numbers", format!("{} in {}", shorten(tok), shorten(&t)))),
            }
        }
        Ok(out)
    }

    /// Parse exactly `k` numbers of an element.
    pub fn numbers_k(&self, n: Node, k: usize) -> Res<Vec<f64>> {
        let v = self.numbers(n)?;
        if v.len() != k {
            return Err(self.bad(n, format!("{k} numbers"), format!("{} numbers ({})", v.len(), shorten(&text(n)))));
        }
        Ok(v)
    }

    /// Optional scalar child (first of `tags`), any value including inf/NaN.
    pub fn opt_f64(&self, p: N<'a, 'input>, tags: &[&str]) -> Res<Option<(f64, N<'a, 'input>)>> {
        match child_any(p, tags) {
            None => Ok(None),
            Some(c) => {
                let v = self.numbers_k(c, 1)?;
                Ok(Some((v[0], c)))
            }
        }
    }

    /// Scalar child with default, checked against a bound when present.
    pub fn f64_or(&self, p: N<'a, 'input>, tags: &[&str], default: f64, bound: Bound, unit: &str) -> Res<f64> {
        match self.opt_f64(p, tags)? {
            None => Ok(default),
            Some((v, c)) => self.check(c, v, bound, unit),
        }
    }

    /// Optional fixed-size vector child, every component checked against `bound`.
    pub fn opt_vec<const K: usize>(&self, p: N<'a, 'input>, tags: &[&str], bound: Bound) -> Res<Option<[f64; K]>> {
        match child_any(p, tags) {
            None => Ok(None),
            Some(c) => {
                let v = self.numbers_k(c, K)?;
                let mut a = [0.0; K];
                for (i, x) in v.iter().enumerate() {
                    a[i] = self.check(c, *x, bound, "")?;
                }
                Ok(Some(a))
            }
        }
    }

    /// Fixed-size vector child with default.
    pub fn vec_or<const K: usize>(
        &self,
        p: N<'a, 'input>,
        tags: &[&str],
        default: [f64; K],
        bound: Bound,
    ) -> Res<[f64; K]> {
        Ok(self.opt_vec::<K>(p, tags, bound)?.unwrap_or(default))
    }

    /// Optional boolean child (`true/false`, case-insensitive, or `1/0`).
    pub fn opt_bool(&self, p: N<'a, 'input>, tags: &[&str]) -> Res<Option<bool>> {
        match child_any(p, tags) {
            None => Ok(None),
            Some(c) => {
                let t = text(c);
                match t.to_ascii_lowercase().as_str() {
                    "true" | "1" => Ok(Some(true)),
                    "false" | "0" => Ok(Some(false)),
                    _ => Err(self.bad(c, "true or false", shorten(&t))),
                }
            }
        }
    }

    /// Boolean child with default.
    pub fn bool_or(&self, p: N<'a, 'input>, tags: &[&str], default: bool) -> Res<bool> {
        Ok(self.opt_bool(p, tags)?.unwrap_or(default))
    }

    /// Optional trimmed text child (first of `tags`) with its node.
    pub fn opt_text(&self, p: N<'a, 'input>, tags: &[&str]) -> Option<(String, N<'a, 'input>)> {
        child_any(p, tags).map(|c| (text(c), c))
    }

    /// The `name` attribute, required non-empty.
    pub fn required_name(&self, n: Node) -> Res<String> {
        match n.attribute("name") {
            Some(s) if !s.trim().is_empty() => Ok(s.trim().to_string()),
            _ => Err(self.bad(n, format!("a non-empty name attribute on <{}>", n.tag_name().name()), "none")),
        }
    }
}
