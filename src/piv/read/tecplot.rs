//! Tecplot ASCII grammar (TITLE, VARIABLES, AUXDATA, ordered POINT/BLOCK zones) shared by
//! Insight `.vec`, PIVlab's Tecplot export and generic `.dat` (spec piv.md 2.3, 2.6, 2.7).

use super::grid::build;
use super::table::{Layout, Rows, bracket_titles};
use super::{Format, Input, frame_from_name, insight, text};
use crate::piv::error::PivError;
use crate::piv::field::PivField;
use std::collections::BTreeMap;

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Word(String),
    Str(String),
    Eq,
}

/// One ordered zone: its `KEY=value` parameters and its numbers with their line numbers.
#[derive(Debug, Default)]
struct Zone {
    params: BTreeMap<String, String>,
    values: Vec<f64>,
    lines: Vec<usize>,
}

/// A parsed Tecplot file.
#[derive(Debug, Default)]
struct Doc {
    variables: Vec<String>,
    aux: BTreeMap<String, String>,
    /// `#` comment lines and header records, as read.
    header: Vec<String>,
    zones: Vec<Zone>,
}

const KEYWORDS: [&str; 6] = [
    "TITLE",
    "VARIABLES",
    "ZONE",
    "DATASETAUXDATA",
    "AUXDATA",
    "FILETYPE",
];

fn lex(line: &str, n: usize, out: &mut Vec<(Tok, usize)>) {
    let mut chars = line.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() || c == ',' {
            chars.next();
        } else if c == '=' {
            chars.next();
            out.push((Tok::Eq, n));
        } else if c == '"' || c == '(' {
            chars.next();
            let close = if c == '"' { '"' } else { ')' };
            out.push((
                Tok::Str(chars.by_ref().take_while(|&d| d != close).collect()),
                n,
            ));
        } else {
            let mut w = String::new();
            while let Some(&d) = chars.peek() {
                if d.is_whitespace() || ",=\"(".contains(d) {
                    break;
                }
                w.push(d);
                chars.next();
            }
            out.push((Tok::Word(w), n));
        }
    }
}

fn is_keyword(t: &Tok) -> bool {
    matches!(t, Tok::Word(w) if KEYWORDS.contains(&w.to_ascii_uppercase().as_str()))
}

impl Doc {
    /// Interpret the header tokens collected since the last data line.
    fn records(&mut self, toks: &[(Tok, usize)], file: &str) -> Result<(), PivError> {
        let mut i = 0;
        let value = |i: usize| match toks.get(i) {
            Some((Tok::Str(s) | Tok::Word(s), _)) => Some(s.clone()),
            _ => None,
        };
        let eq = |i: usize| matches!(toks.get(i), Some((Tok::Eq, _)));
        while i < toks.len() {
            let (tok, n) = &toks[i];
            let kw = match tok {
                Tok::Word(w) if is_keyword(tok) => w.to_ascii_uppercase(),
                Tok::Word(w) | Tok::Str(w) => {
                    return Err(PivError::line(file, *n, format!("unexpected '{w}'")));
                }
                Tok::Eq => return Err(PivError::line(file, *n, "unexpected '='")),
            };
            i += 1;
            match kw.as_str() {
                "VARIABLES" => {
                    i += usize::from(eq(i));
                    while let Some(v) = value(i).filter(|_| !is_keyword(&toks[i].0)) {
                        self.variables.push(v);
                        i += 1;
                    }
                }
                "ZONE" => {
                    self.zones.push(Zone::default());
                    while toks.get(i).is_some_and(|t| !is_keyword(&t.0)) && eq(i + 1) {
                        let (k, v) = (
                            value(i).unwrap_or_default(),
                            value(i + 2).unwrap_or_default(),
                        );
                        if let Some(z) = self.zones.last_mut() {
                            z.params.insert(k.to_ascii_uppercase(), v);
                        }
                        i += 3;
                    }
                }
                "DATASETAUXDATA" | "AUXDATA" => {
                    if let (Some(k), true, Some(v)) = (value(i), eq(i + 1), value(i + 2)) {
                        self.aux.insert(k, v);
                    }
                    i += 3;
                }
                _ => {
                    // TITLE / FILETYPE: `= value`.
                    if let (true, Some(v)) = (eq(i), value(i + 1)) {
                        self.aux.insert(kw, v);
                    }
                    i += 2;
                }
            }
        }
        Ok(())
    }

    fn parse(src: &str, file: &str) -> Result<Self, PivError> {
        let mut doc = Doc::default();
        let mut pending = Vec::new();
        for (n, line) in text::lines(src) {
            if line.is_empty() {
                continue;
            }
            if line.starts_with('#') {
                doc.header.push(line.to_string());
            } else if text::is_numeric_start(line) {
                if !pending.is_empty() {
                    doc.records(&pending, file)?;
                    pending.clear();
                }
                let zone = doc
                    .zones
                    .last_mut()
                    .ok_or_else(|| PivError::line(file, n, "data before any ZONE record"))?;
                for t in text::tokens(line, false) {
                    zone.values.push(text::number(t, file, n)?);
                    zone.lines.push(n);
                }
            } else {
                doc.header.push(line.to_string());
                lex(line, n, &mut pending);
            }
        }
        doc.records(&pending, file)?;
        Ok(doc)
    }
}

/// Read a Tecplot-grammar file; `--frame` picks the zone (spec piv.md 2.7).
pub fn read(input: &Input) -> Result<PivField, PivError> {
    let file = input.name.as_str();
    let doc = Doc::parse(&input.text(), file)?;
    let k = input.opts.frame.unwrap_or(0);
    let nz = doc.zones.len();
    let zone = doc
        .zones
        .get(k)
        .ok_or_else(|| input.err(format!("frame {k} not in the file ({nz} zones)")))?;
    let nvar = doc.variables.len();
    let first = zone.lines.first().copied().unwrap_or(1);
    let mut layout = Layout::from_titles(&doc.variables, file, first)?;
    if layout.units.iter().all(Option::is_none) {
        // PIVlab's Tecplot export gives the units on a `# x [m] y [m] …` comment line.
        if let Some(t) = doc
            .header
            .iter()
            .map(|h| bracket_titles(h))
            .find(|t| t.len() >= 4)
        {
            let units = Layout::from_titles(&t, file, first)?.units;
            layout.units = (0..nvar).map(|i| units.get(i).cloned().flatten()).collect();
        }
    }
    let param = |key: &str| zone.params.get(key).map(|s| s.to_ascii_uppercase());
    let block = param("F")
        .or(param("DATAPACKING"))
        .is_some_and(|p| p.contains("BLOCK"));
    let nv = zone.values.len();
    let nodes = if block {
        let dim = |key: &str| {
            zone.params
                .get(key)
                .and_then(|s| s.parse::<usize>().ok())
                .unwrap_or(1)
        };
        dim("I") * dim("J") * dim("K")
    } else {
        nv / nvar.max(1)
    };
    if nodes * nvar != nv {
        let last = zone.lines.last().copied().unwrap_or(first);
        return Err(input.err_at(last, format!("{nv} values do not fill {nvar} variables")));
    }
    let mut rows = Rows::new(&layout);
    let mut vals = vec![0.0; nvar];
    for r in 0..nodes {
        let at = |c: usize| if block { c * nodes + r } else { r * nvar + c };
        vals.iter_mut()
            .enumerate()
            .for_each(|(c, v)| *v = zone.values[at(c)]);
        rows.push(
            &layout,
            &vals,
            input.opts.keep_interpolated,
            file,
            zone.lines[at(0)],
        )?;
    }
    let mut meta = input.meta(doc.header.clone());
    meta.source.aux.extend(doc.aux.clone());
    meta.source.aux.extend(
        zone.params
            .iter()
            .map(|(k, v)| (format!("ZONE.{k}"), v.clone())),
    );
    meta.source.aux.insert("zones".into(), nz.to_string());
    meta.time_s = zone.params.get("SOLUTIONTIME").and_then(|s| s.parse().ok());
    if nz > 1 {
        meta.source.frame = Some(k as u64);
    } else if let Some(f) = doc.aux.get("TITLE").and_then(|t| frame_from_name(t)) {
        // Insight: the TITLE holds the source file name (`…Run000001.T000….vec`).
        meta.source.frame = Some(f);
    }
    let (lu, vu) = layout.xu_units();
    let (mut lu, mut vu) = (
        lu.unwrap_or("m").to_string(),
        vu.unwrap_or("m/s").to_string(),
    );
    if input.format == Format::Insight {
        insight::adjust(&doc.aux, &mut meta, &mut vu);
    } else if layout.xu_units() == (None, None) {
        meta.source
            .aux
            .insert("units".into(), "none in the file: m and m/s assumed".into());
        (lu, vu) = ("m".into(), "m/s".into());
    }
    input.set_units(&mut meta, &lu, &vu)?;
    build(rows, meta)
}
