//! `documentation/index.html`: the model's own introduction, an optional note (e.g. the
//! certified bounds of a design), and the variable table with units and start values.

use crate::text::{escape, number};
use fmi2cs::{Array, Variable};
use fmi3cs::table::{Causality3, type_name, variables3};
use std::fmt::Write;

/// The page's head, title, introduction and optional "Design" section.
fn head(h: &mut String, title: &str, intro_html: &str, note_html: &str) {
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
}

/// The heading and header row of the variable table.
fn variables_table(h: &mut String) {
    h.push_str(
        "<h2>Variables</h2>\n<table><tr><th>name</th><th>value reference</th><th>causality</th>\
         <th>type</th><th>unit</th><th>start</th><th>description</th></tr>\n",
    );
}

/// One row of the variable table, a cell per field (`start` as shown: already formatted).
struct Row<'a> {
    name: &'a str,
    vr: u32,
    causality: &'a str,
    ty: &'a str,
    unit: &'a str,
    start: &'a str,
    description: &'a str,
}

/// Writes one row of the variable table.
fn row(h: &mut String, r: &Row) {
    let _ = writeln!(
        h,
        "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
        escape(r.name),
        r.vr,
        r.causality,
        r.ty,
        escape(r.unit),
        r.start,
        escape(r.description)
    );
}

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
    head(&mut h, title, intro_html, note_html);
    variables_table(&mut h);
    for v in variables {
        let start = start(v.vr).map(number).unwrap_or_default();
        row(
            &mut h,
            &Row {
                name: v.name,
                vr: v.vr,
                causality: v.causality.name(),
                ty: v.ty.name(),
                unit: v.unit,
                start: &start,
                description: v.description,
            },
        );
    }
    h.push_str("</table>\n</body></html>\n");
    h
}

/// The FMI 3.0 page: as [`documentation_html`], with the variables of the FMI 3.0 table
/// ([`fmi3cs::table`]: `time`, each array once with its start values row-major, the FMI 3.0
/// type names). An `Err` names an array that cannot be declared.
pub fn documentation_html3(
    title: &str,
    intro_html: &str,
    note_html: &str,
    variables: &[Variable],
    arrays: &[Array],
    start: impl Fn(u32) -> Option<f64>,
) -> Result<String, String> {
    let table = variables3(variables, arrays)?;
    let mut h = String::new();
    head(&mut h, title, intro_html, note_html);
    variables_table(&mut h);
    for v in &table {
        let starts: Vec<String> = if v.causality == Causality3::Independent {
            vec![]
        } else {
            v.elements
                .iter()
                .filter_map(|&e| start(e).map(number))
                .collect()
        };
        let ty = if v.dimensions.is_empty() {
            type_name(v.ty).to_string()
        } else {
            let dims: Vec<String> = v.dimensions.iter().map(usize::to_string).collect();
            format!("{}[{}]", type_name(v.ty), dims.join(","))
        };
        row(
            &mut h,
            &Row {
                name: &v.name,
                vr: v.vr,
                causality: v.causality.name(),
                ty: &ty,
                unit: v.unit,
                start: &starts.join(" "),
                description: &v.description,
            },
        );
    }
    h.push_str("</table>\n</body></html>\n");
    Ok(h)
}
