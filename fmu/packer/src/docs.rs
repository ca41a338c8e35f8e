//! `documentation/index.html`: the model's own introduction, an optional note (e.g. the
//! certified bounds of a design), and the variable table with units and start values.

use crate::text::{escape, number};
use fmi2cs::Variable;
use std::fmt::Write;

/// The page titled `title`; `intro_html` and `note_html` are trusted HTML (the note, if not
/// empty, goes into a "Design" section); `start(vr)` gives the start values shown.
pub fn documentation_html(
    title: &str,
    intro_html: &str,
    note_html: &str,
    variables: &[Variable],
    start: impl Fn(u32) -> Option<f64>,
) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #999;padding:2px 6px}}code{{white-space:nowrap}}</style></head><body>
"#,
        escape(title)
    );
    h.push_str(intro_html);
    if !note_html.is_empty() {
        let _ = write!(h, "<h2>Design</h2>\n{note_html}\n");
    }
    h.push_str(
        "<h2>Variables</h2>\n<table><tr><th>name</th><th>value reference</th><th>causality</th>\
         <th>type</th><th>unit</th><th>start</th><th>description</th></tr>\n",
    );
    for v in variables {
        let start = start(v.vr).map(number).unwrap_or_default();
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{start}</td><td>{}</td></tr>",
            escape(v.name),
            v.vr,
            v.causality.name(),
            v.ty.name(),
            escape(v.unit),
            escape(v.description)
        );
    }
    h.push_str("</table>\n</body></html>\n");
    h
}
