//! LaVision DaVis ASCII export: `#DaVis` header, tabs, decimal commas, masked zeros (spec piv.md 2.4).

use super::Input;
use super::grid::build;
use super::table::Table;
use super::text;
use crate::piv::error::PivError;
use crate::piv::field::PivField;

/// Read a DaVis `.txt`; exact-zero vectors are invalid unless `--keep-zeros` (spec piv.md 2.4).
pub fn read(input: &Input) -> Result<PivField, PivError> {
    input.single_frame()?;
    let src = input.text();
    let mut lines = text::lines(&src).filter(|(_, l)| !l.is_empty());
    let (_, head) = lines.next().ok_or_else(|| input.err("empty file"))?;
    let quoted: Vec<&str> = head.split('"').skip(1).step_by(2).collect();
    let words: Vec<&str> = head
        .split('"')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let mut meta = input.meta(vec![head.to_string()]);
    let aux = &mut meta.source.aux;
    aux.insert("version".into(), words.get(1).unwrap_or(&"").to_string());
    aux.insert("kind".into(), words.get(2).unwrap_or(&"").to_string());
    aux.insert(
        "header_ints".into(),
        words.get(3..).unwrap_or(&[]).join(" "),
    );
    let unit = |k: usize| quoted.get(2 * k + 1).copied();
    let (Some(lu), Some(vu)) = (unit(0), unit(2)) else {
        return Err(input.err_at(1, "DaVis header without (quantity, unit) pairs"));
    };
    input.set_units(&mut meta, lu, vu)?;
    let mut table = Table::default();
    for (n, line) in lines {
        let vals = text::numbers(line, true, &input.name, n)?;
        table.push(&vals, true, &input.name, n, |ncols| {
            let mut titles: Vec<String> = ["x", "y", "u", "v"].map(String::from).to_vec();
            titles.extend((titles.len()..ncols).map(|c| format!("c{c}")));
            Ok(titles)
        })?;
    }
    let (_, rows) = table.finish(&input.name)?;
    build(rows, meta)
}
