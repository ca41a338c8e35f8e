//! The `fmuResourceLocation` of `fmi2Instantiate`: a `file:` URI, percent-encoded (a space is
//! `%20`). Accepted forms: `file:///abs/path`, `file://localhost/abs/path`, `file:/abs/path`.
//! On Windows the path of `file:///C:/dir` is `C:/dir` (RFC 8089, appendix E.2): the slash
//! before the drive letter is dropped there, and only there.

use std::path::PathBuf;

/// The local directory a `file:` URI names, percent-decoded; an error text says what is wrong.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resource location `{uri}` is not a file: URI"))?;
    let path = if let Some(auth) = rest.strip_prefix("//") {
        // An authority follows `//`: empty or localhost.
        let slash = auth.find('/').unwrap_or(auth.len());
        let host = &auth[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "resource location `{uri}` names the remote host `{host}`"
            ));
        }
        &auth[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("resource location `{uri}` is not an absolute path"));
    }
    let bytes = percent_decode(path)
        .ok_or_else(|| format!("resource location `{uri}` has a malformed percent escape"))?;
    let text = String::from_utf8(bytes)
        .map_err(|_| format!("resource location `{uri}` does not decode to UTF-8"))?;
    if cfg!(windows)
        && let Some(drive) = without_slash_before_drive(&text)
    {
        return Ok(PathBuf::from(drive));
    }
    Ok(PathBuf::from(text))
}

/// `C:/dir` for the decoded URI path `/C:/dir` (a slash, one ASCII letter, a colon, then a slash
/// or the end): the Windows path of a `file:` URI with a drive letter (RFC 8089, appendix E.2).
/// `None` for every other path.
fn without_slash_before_drive(path: &str) -> Option<&str> {
    let rest = path.strip_prefix('/')?;
    let b = rest.as_bytes();
    let drive = b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':';
    (drive && (b.len() == 2 || b[2] == b'/' || b[2] == b'\\')).then_some(rest)
}

/// The value of one hexadecimal digit (RFC 3986 HEXDIG: 0-9, A-F, a-f), nothing else.
fn hex_digit(b: u8) -> Option<u8> {
    char::from(b).to_digit(16).map(|d| d as u8)
}

/// Decodes `%XX` escapes (exactly two hex digits each); `None` for a malformed escape.
/// (`u8::from_str_radix` is not used: it accepts a sign, so `%+1` would decode to 0x01.)
fn percent_decode(s: &str) -> Option<Vec<u8>> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hi = hex_digit(*b.get(i + 1)?)?;
            let lo = hex_digit(*b.get(i + 2)?)?;
            out.push(hi << 4 | lo);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drive_letter_paths_lose_the_leading_slash() {
        assert_eq!(
            without_slash_before_drive("/C:/dir/resources"),
            Some("C:/dir/resources")
        );
        assert_eq!(without_slash_before_drive("/c:"), Some("c:"));
        assert_eq!(without_slash_before_drive("/C:\\dir"), Some("C:\\dir"));
        assert_eq!(without_slash_before_drive("/tmp/C:/x"), None);
        assert_eq!(without_slash_before_drive("/CD:/x"), None);
        assert_eq!(without_slash_before_drive("/1:/x"), None);
        assert_eq!(without_slash_before_drive("C:/x"), None);
        // On this host (not Windows) the URI's path is kept as it is.
        if !cfg!(windows) {
            assert_eq!(
                file_uri_to_path("file:///C:/dir/resources"),
                Ok(PathBuf::from("/C:/dir/resources"))
            );
        }
    }

    #[test]
    fn decodes_spaces_and_forms() {
        let want = PathBuf::from("/tmp/my fmu/resources/");
        assert_eq!(
            file_uri_to_path("file:///tmp/my%20fmu/resources/"),
            Ok(want.clone())
        );
        assert_eq!(
            file_uri_to_path("file:/tmp/my%20fmu/resources/"),
            Ok(want.clone())
        );
        assert_eq!(
            file_uri_to_path("file://localhost/tmp/my%20fmu/resources/"),
            Ok(want)
        );
        assert_eq!(
            file_uri_to_path("file:///a/%C3%A9").unwrap(),
            PathBuf::from("/a/\u{e9}")
        );
        // Both cases of hex digits; a literal multi-byte character passes through.
        assert_eq!(
            file_uri_to_path("file:///a/%c3%a9%2B%2b/\u{e9}").unwrap(),
            PathBuf::from("/a/\u{e9}++/\u{e9}")
        );
    }

    #[test]
    fn rejects_what_it_cannot_use() {
        assert!(
            file_uri_to_path("http://x/y")
                .unwrap_err()
                .contains("not a file: URI")
        );
        assert!(
            file_uri_to_path("file://host/y")
                .unwrap_err()
                .contains("remote host")
        );
        assert!(
            file_uri_to_path("file:///a%2")
                .unwrap_err()
                .contains("percent escape")
        );
        assert!(
            file_uri_to_path("file:///a%zz")
                .unwrap_err()
                .contains("percent escape")
        );
        // Exactly two hex digits: no sign, no space, no multi-byte character.
        for bad in [
            "%+1", "%-1", "%+f", "% 1", "%1", "%", "%g0", "%\u{e9}0", "%0\u{e9}",
        ] {
            assert!(
                file_uri_to_path(&format!("file:///a{bad}/b"))
                    .unwrap_err()
                    .contains("percent escape"),
                "{bad} accepted"
            );
        }
        assert!(
            file_uri_to_path("file:rel")
                .unwrap_err()
                .contains("absolute")
        );
    }
}
