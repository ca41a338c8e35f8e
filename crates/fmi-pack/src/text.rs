//! The text conventions of every generated file: one escaper for XML and HTML, one number format.

/// Escapes the five XML special characters for use in an attribute or text (XML and HTML).
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A number as the generated files write it: the shortest text that parses back to the same f64.
pub fn number(x: f64) -> String {
    format!("{x:?}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_handles_markup() {
        assert_eq!(
            escape("a<b & \"c\" 'd'"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;"
        );
    }

    #[test]
    fn numbers_round_trip() {
        for x in [0.01, 60.0, -3.25, 1e-300, 0.1 + 0.2] {
            assert_eq!(number(x).parse::<f64>(), Ok(x));
        }
        assert_eq!(number(60.0), "60.0");
    }
}
