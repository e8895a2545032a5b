//! OpenPIV text, old 4/5-column and new 6-column forms (spec piv.md 2.2).

use super::Input;
use super::grid::{Meta, build};
use super::table::{Rows, Table};
use super::text;
use crate::piv::error::PivError;
use crate::piv::field::PivField;

/// A whitespace/comma table with optional `# x y u v …` title line.
pub struct Parsed {
    /// The `#` lines, without the data.
    pub header: Vec<String>,
    pub rows: Rows,
}

fn positional(ncols: usize) -> Option<Vec<String>> {
    let names: &[&str] = match ncols {
        4 => &["x", "y", "u", "v"],
        5 => &["x", "y", "u", "v", "s2n"],
        6 => &["x", "y", "u", "v", "flags", "mask"],
        _ => return None,
    };
    Some(names.iter().map(|s| s.to_string()).collect())
}

/// Read the `#` header and the numeric rows; columns by title or by count (spec piv.md 2.2).
pub fn table(input: &Input, src: &str) -> Result<Parsed, PivError> {
    let mut header = Vec::new();
    let mut titles: Option<Vec<String>> = None;
    let mut table = Table::default();
    for (n, line) in text::lines(src) {
        if line.is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix('#') {
            header.push(line.to_string());
            let toks: Vec<String> = text::tokens(rest, false).map(str::to_string).collect();
            if toks.len() >= 4 && toks[0].eq_ignore_ascii_case("x") {
                titles = Some(toks);
            }
            continue;
        }
        let vals = text::numbers(line, false, &input.name, n)?;
        table.push(
            &vals,
            input.opts.keep_interpolated,
            &input.name,
            n,
            |ncols| {
                titles.take().or_else(|| positional(ncols)).ok_or_else(|| {
                    input.err_at(
                        n,
                        format!("expected 4-6 columns (x y u v [s2n | flags mask]), got {ncols}"),
                    )
                })
            },
        )?;
    }
    let (_, rows) = table.finish(&input.name)?;
    Ok(Parsed { header, rows })
}

/// Read an OpenPIV file: px and px/frame, y-up unless `--y-down` (spec piv.md 2.2).
pub fn read(input: &Input) -> Result<PivField, PivError> {
    input.single_frame()?;
    let t = table(input, &input.text())?;
    let meta: Meta = input.meta(t.header);
    build(t.rows, meta)
}
