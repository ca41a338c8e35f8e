//! File names from user text, and paths that must stay inside an output folder.
//!
//! A **slug** keeps the characters `A-Z a-z 0-9 _ - .` of the text and replaces every other
//! character (a `/`, a space, `#`, any non-ASCII character) by `_`; a leading `.` also becomes
//! `_` (so no slug is hidden, `.` or `..`), and the slug is cut to [`SLUG_MAX`] bytes. A slug is
//! never a path: it has no separator and is never empty. Text that is already a slug is its own
//! slug, so the usual names (`leader`, `follower1`) keep their files' names.
//!
//! The **collision rule** ([`Slugs`]): within one output folder, names are given slugs in order;
//! a slug that an earlier name already took gets `-2`, `-3`, ... (the base cut so the whole
//! stays within [`SLUG_MAX`]), so two names never share a file.

use crate::GuardError;
use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

/// The longest slug, in bytes (far below the 255 of common file systems, leaving room for a
/// suffix such as `_relative_position.png`).
pub const SLUG_MAX: usize = 64;

/// Whether `c` is kept as it is in a slug.
fn kept(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')
}

/// Why `text` cannot name anything, if it cannot: it is empty, or it has a character that no
/// XML 1.0 document can hold (U+0000 to U+001F but tab, newline and carriage return; U+FFFE,
/// U+FFFF), so it could not be written into an FMU's modelDescription.xml, an SSP's XML or a
/// report. Tab, newline, quotes, commas, `/` and any other character are fine: file names use
/// the [`slug`], CSV quotes what it must.
pub fn name_problem(text: &str) -> Option<&'static str> {
    let unwritable = |c: char| matches!(c, '\0'..='\u{8}' | '\u{b}' | '\u{c}' | '\u{e}'..='\u{1f}' | '\u{fffe}' | '\u{ffff}');
    if text.is_empty() {
        Some("it is empty")
    } else if text.chars().any(unwritable) {
        Some(
            "it has a control character that XML cannot hold (NUL, U+0001 to U+001F but tab, newline, CR)",
        )
    } else {
        None
    }
}

/// Refuses text that cannot name anything ([`name_problem`]).
pub fn check_name(text: &str) -> Result<(), GuardError> {
    match name_problem(text) {
        None => Ok(()),
        Some(reason) => Err(GuardError::Name {
            text: text.to_string(),
            reason,
        }),
    }
}

/// The slug of `text` (the rule in the [module docs](self)); empty text gives `_`.
///
/// ```
/// use output_guard::slug;
/// assert_eq!(slug("follower1"), "follower1");
/// assert_eq!(slug("../../escape"), "_._.._escape");
/// assert_eq!(slug("bot #1"), "bot__1");
/// assert_eq!(slug(&"x".repeat(300)).len(), output_guard::SLUG_MAX);
/// ```
pub fn slug(text: &str) -> String {
    let mut s: String = text
        .chars()
        .map(|c| if kept(c) { c } else { '_' })
        .take(SLUG_MAX)
        .collect();
    if s.starts_with('.') {
        s.replace_range(0..1, "_");
    }
    if s.is_empty() {
        s.push('_');
    }
    s
}

/// Slugs of the names written into one folder, unique by the collision rule of the
/// [module docs](self).
#[derive(Debug, Default, Clone)]
pub struct Slugs {
    taken: BTreeSet<String>,
}

impl Slugs {
    /// No slug taken yet.
    pub fn new() -> Slugs {
        Slugs::default()
    }

    /// The slug of `text`, made unique among those this set already gave.
    pub fn unique(&mut self, text: &str) -> String {
        let base = slug(text);
        let mut candidate = base.clone();
        let mut n = 2u64;
        while self.taken.contains(&candidate) {
            let suffix = format!("-{n}");
            let keep = SLUG_MAX.saturating_sub(suffix.len()).min(base.len());
            candidate = format!("{}{suffix}", &base[..keep]);
            n += 1;
        }
        self.taken.insert(candidate.clone());
        candidate
    }
}

/// `rel` as a relative path that stays inside its folder: no root, no drive prefix, no `..`
/// (`.` components are dropped). Used for paths a user wrote that name a file inside an output
/// (a resource of an archive, a file inside `--out`).
pub fn relative_inside(rel: &Path) -> Result<PathBuf, GuardError> {
    let outside = |reason| GuardError::Outside {
        path: rel.to_path_buf(),
        dir: PathBuf::from("."),
        reason,
    };
    let mut out = PathBuf::new();
    for c in rel.components() {
        match c {
            Component::Normal(p) => out.push(p),
            Component::CurDir => {}
            Component::ParentDir => return Err(outside("it has a `..` component")),
            Component::RootDir | Component::Prefix(_) => return Err(outside("it is absolute")),
        }
    }
    if out.as_os_str().is_empty() {
        return Err(outside("it names no file"));
    }
    Ok(out)
}

/// `dir/name` where `name` must be one plain file name (no separator, not `.` or `..`): the
/// check every file a command derives from user text goes through before it is written.
pub fn join_inside(dir: &Path, name: &str) -> Result<PathBuf, GuardError> {
    let mut parts = Path::new(name).components();
    match (parts.next(), parts.next()) {
        (Some(Component::Normal(p)), None) if p == name => Ok(dir.join(p)),
        _ => Err(GuardError::Outside {
            path: PathBuf::from(name),
            dir: dir.to_path_buf(),
            reason: "a file name derived from user text must be one plain name",
        }),
    }
}

/// Whether `path` lies inside `dir`, both made absolute and resolved (symbolic links followed)
/// as far as they exist; the part of `path` that does not exist yet must have no `..`.
pub fn is_inside(dir: &Path, path: &Path) -> bool {
    let Ok(dir) = std::fs::canonicalize(dir) else {
        return false;
    };
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        match std::env::current_dir() {
            Ok(cwd) => cwd.join(path),
            Err(_) => return false,
        }
    };
    // Resolve the longest existing ancestor, then append the rest (which must not climb).
    let mut existing = abs.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(real) = std::fs::canonicalize(existing) {
            let mut full = real;
            for part in rest.iter().rev() {
                match part {
                    Component::Normal(p) => full.push(p),
                    Component::CurDir => {}
                    _ => return false,
                }
            }
            return full.starts_with(&dir);
        }
        match (existing.parent(), existing.components().next_back()) {
            (Some(parent), Some(last)) => {
                rest.push(last);
                existing = parent;
            }
            _ => return false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_keep_safe_names_and_turn_the_rest_into_one_plain_name() {
        for safe in ["leader", "follower1", "f-2", "a.b_c"] {
            assert_eq!(slug(safe), safe);
        }
        for (text, want) in [
            ("../../escape", "_._.._escape"),
            ("a/b", "a_b"),
            ("bot #1", "bot__1"),
            (".hidden", "_hidden"),
            ("..", "_."),
            (".", "_"),
            ("", "_"),
            ("été", "_t_"),
        ] {
            assert_eq!(slug(text), want, "{text:?}");
            assert!(join_inside(Path::new("o"), &slug(text)).is_ok(), "{text:?}");
        }
        assert_eq!(slug(&"é".repeat(300)).len(), SLUG_MAX);
    }

    #[test]
    fn colliding_slugs_get_a_numbered_suffix_within_the_cap() {
        let mut s = Slugs::new();
        assert_eq!(s.unique("a/b"), "a_b");
        assert_eq!(s.unique("a_b"), "a_b-2");
        assert_eq!(s.unique("a#b"), "a_b-3");
        let long = "y".repeat(100);
        assert_eq!(s.unique(&long).len(), SLUG_MAX);
        let second = s.unique(&long);
        assert_eq!(second.len(), SLUG_MAX);
        assert!(second.ends_with("-2"));
    }

    #[test]
    fn names_with_control_characters_or_empty_are_refused() {
        assert!(check_name("bot #1").is_ok());
        assert!(check_name("two\nlines\tand a tab").is_ok());
        for bad in ["", "nul\0", "bell\u{7}", "esc\u{1b}"] {
            let e = check_name(bad).unwrap_err().to_string();
            assert!(e.contains("cannot be a file name"), "{e}");
        }
    }

    #[test]
    fn relative_paths_that_climb_or_are_absolute_are_refused() {
        assert_eq!(
            relative_inside(Path::new("./g/f.json")).unwrap(),
            PathBuf::from("g/f.json")
        );
        for bad in ["../f.json", "g/../../f", "/etc/passwd", ".", ""] {
            assert!(relative_inside(Path::new(bad)).is_err(), "{bad}");
        }
        for bad in ["a/b", "..", ".", "", "/x"] {
            assert!(join_inside(Path::new("o"), bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn is_inside_resolves_links_and_refuses_climbing() {
        let base = std::env::temp_dir().join(format!("og-inside-{}", std::process::id()));
        let out = base.join("out");
        std::fs::create_dir_all(&out).unwrap();
        assert!(is_inside(&out, &out.join("a/b.png")));
        assert!(!is_inside(&out, &out.join("../b.png")));
        assert!(!is_inside(&out, &base.join("b.png")));
        std::os::unix::fs::symlink(&base, out.join("up")).unwrap();
        assert!(
            !is_inside(&out, &out.join("up/x")),
            "a link out of the folder"
        );
        std::fs::remove_dir_all(&base).unwrap();
    }
}
