//! Number formatting shared by the tables, the Markdown and the HTML.

/// `v` with `sig` significant digits in plain notation (no exponent for the magnitudes met here);
/// `—` for NaN / non-finite.
pub(crate) fn sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return "—".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    let dec = (sig as i32 - 1 - mag).clamp(0, 10) as usize;
    format!("{v:.dec$}")
}

/// `v` with a fixed number of decimals; `—` for non-finite.
pub(crate) fn fixed(v: f64, dec: usize) -> String {
    if v.is_finite() { format!("{v:.dec$}") } else { "—".into() }
}

/// Optional value with fixed decimals; `—` for `None`.
pub(crate) fn opt_fixed(v: Option<f64>, dec: usize) -> String {
    v.map_or_else(|| "—".into(), |v| fixed(v, dec))
}

/// Escape text for HTML element content and attribute values.
pub(crate) fn html_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// A value quoted from the paper, with the digits the paper gives (shortest form); `—` for `None`.
pub(crate) fn paper(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |v| format!("{v}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.012345, 3), "0.0123");
        assert_eq!(sig(123.456, 4), "123.5");
        assert_eq!(sig(12345.0, 3), "12345");
        assert_eq!(sig(f64::NAN, 3), "—");
        assert_eq!(html_escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        assert_eq!(paper(Some(74.2)), "74.2");
        assert_eq!(paper(Some(60.0)), "60");
    }
}
