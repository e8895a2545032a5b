//! PIVlab ASCII chart output and single-frame MAT v5 export; y-down by default (spec piv.md 2.6).

use super::Input;
use super::grid::build;
use super::table::{Layout, Rows, Table, bracket_titles};
use super::text;
use crate::piv::error::PivError;
use crate::piv::field::PivField;

/// The number after `label` in a PIVlab FRAME line.
fn after<'a>(line: &'a str, label: &str) -> Option<&'a str> {
    let rest = &line[line.find(label)? + label.len()..];
    text::tokens(rest, false).next()
}

/// Read PIVlab's ASCII export: 0–3 header lines, any separator, y fastest (spec piv.md 2.6).
pub fn read_ascii(input: &Input) -> Result<PivField, PivError> {
    input.single_frame()?;
    let src = input.text();
    let mut header = Vec::new();
    let mut titles: Option<Vec<String>> = None;
    let mut calxy = None;
    let mut table = Table::default();
    for (n, line) in text::lines(&src).filter(|(_, l)| !l.is_empty()) {
        if !text::is_numeric_start(line) {
            header.push(line.to_string());
            if line.starts_with("FRAME:") {
                calxy = after(line, "(px -> m):").and_then(|s| s.parse::<f64>().ok());
            } else if line.contains('[') {
                titles = Some(bracket_titles(line));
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
                if let Some(t) = titles.clone() {
                    return Ok(t);
                }
                // No title line: x y u v typevector, units from the calibration factor.
                let unit = if calxy.is_none_or(|c| c == 1.0) {
                    ["px", "px/frame"]
                } else {
                    ["m", "m/s"]
                };
                let mut t = vec![
                    format!("x [{}]", unit[0]),
                    format!("y [{}]", unit[0]),
                    format!("u [{}]", unit[1]),
                    format!("v [{}]", unit[1]),
                    "Vector type [-]".into(),
                ];
                t.extend((5..ncols).map(|c| format!("c{c} [-]")));
                Ok(t)
            },
        )?;
    }
    let (layout, rows) = table.finish(&input.name)?;
    let mut meta = input.meta(header.clone());
    let frame_line = header.iter().find(|h| h.starts_with("FRAME:"));
    if let Some(f) = frame_line
        .and_then(|h| after(h, "FRAME:"))
        .and_then(|s| s.parse().ok())
    {
        meta.source.frame = Some(f);
    }
    if let Some(h) = frame_line {
        for (key, label) in [("calxy", "(px -> m):"), ("calu", "(px/frame -> m/s):")] {
            if let Some(v) = after(h, label) {
                meta.source.aux.insert(key.into(), v.into());
            }
        }
    }
    let (lu, vu) = layout.xu_units();
    input.set_units(&mut meta, lu.unwrap_or("px"), vu.unwrap_or("px/frame"))?;
    build(rows, meta)
}

/// A real MAT v5 matrix as (rows, cols, column-major data).
fn matrix(mat: &matfile::MatFile, name: &str) -> Option<(usize, usize, Vec<f64>)> {
    let a = mat.find_by_name(name)?;
    let size = a.size();
    let data: Vec<f64> = match a.data() {
        matfile::NumericData::Double { real, .. } => real.clone(),
        matfile::NumericData::Single { real, .. } => real.iter().map(|&v| f64::from(v)).collect(),
        matfile::NumericData::UInt8 { real, .. } => real.iter().map(|&v| f64::from(v)).collect(),
        matfile::NumericData::Int32 { real, .. } => real.iter().map(|&v| f64::from(v)).collect(),
        matfile::NumericData::Int64 { real, .. } => real.iter().map(|&v| v as f64).collect(),
        _ => return None,
    };
    (size.len() == 2 && !data.is_empty()).then(|| (size[0], size[1], data))
}

/// Read a single-frame PIVlab MAT v5 export; velocity smoothed → filtered → original (spec piv.md 2.6).
pub fn read_mat(input: &Input) -> Result<PivField, PivError> {
    input.single_frame()?;
    let mat = matfile::MatFile::parse(input.bytes.as_slice())
        .map_err(|e| input.err(format!("MAT v5: {e}")))?;
    let stage = ["smoothed", "filtered", "original"]
        .into_iter()
        .find_map(|s| {
            let (u, v) = (
                matrix(&mat, &format!("u_{s}"))?,
                matrix(&mat, &format!("v_{s}"))?,
            );
            let tv_stage = if s == "smoothed" { "filtered" } else { s };
            Some((s, u, v, matrix(&mat, &format!("typevector_{tv_stage}"))))
        });
    let (Some(x), Some(y), Some((stage, u, v, tv))) = (matrix(&mat, "x"), matrix(&mat, "y"), stage)
    else {
        return Err(
            input.err("no x, y, u_*, v_* matrices: cell arrays need MAT 7.3 or ASCII export")
        );
    };
    let n = x.2.len();
    if [&y, &u, &v].iter().any(|m| m.2.len() != n) || tv.as_ref().is_some_and(|t| t.2.len() != n) {
        return Err(input.err("x, y, u, v, typevector differ in size"));
    }
    let scalar = |k: &str| matrix(&mat, k).map(|m| m.2[0]);
    let titles: Vec<String> = ["x", "y", "u", "v", "typevector"]
        .map(String::from)
        .to_vec();
    let layout = Layout::from_titles(&titles, &input.name, 0)?;
    let mut rows = Rows::new(&layout);
    for k in 0..n {
        let t = tv.as_ref().map_or(1.0, |t| t.2[k]);
        let vals = [x.2[k], y.2[k], u.2[k], v.2[k], t];
        rows.push(&layout, &vals, input.opts.keep_interpolated, &input.name, 0)?;
    }
    let mut meta = input.meta(Vec::new());
    meta.source.aux.insert("stage".into(), stage.into());
    meta.source
        .aux
        .insert("matrix".into(), format!("{}x{}", x.0, x.1));
    let calxy = scalar("calxy");
    for (key, val) in [("calxy", calxy), ("calu", scalar("calu"))] {
        if let Some(val) = val {
            meta.source.aux.insert(key.into(), val.to_string());
        }
    }
    // PIVlab stores calibrated arrays when calxy ≠ 1.
    let (lu, vu) = if calxy.is_none_or(|c| c == 1.0) {
        ("px", "px/frame")
    } else {
        ("m", "m/s")
    };
    input.set_units(&mut meta, lu, vu)?;
    build(rows, meta)
}
