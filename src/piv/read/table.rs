//! Column roles by name, flag semantics and the row table every reader fills (spec piv.md 2.2–2.7).

use crate::piv::error::PivError;

/// How a flag column decides validity (spec piv.md 2.2, 2.3, 2.6, 2.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlagKind {
    /// Insight CHC: valid if > 0.
    Chc,
    /// Tecplot/PIVlab `isNaN`: valid if 0.
    IsNan,
    /// `isValid`: valid if ≠ 0.
    IsValid,
    /// PIVlab typevector: 0 masked, 1 regular, 2 interpolated.
    TypeVector,
    /// OpenPIV flags: 0 valid, 1 invalid, 2 interpolated (with an optional mask column).
    OpenPiv,
}

/// Where x, y, u, v, flags and extra columns sit in a row (spec piv.md 2.7).
#[derive(Clone, Debug)]
pub struct Layout {
    pub ncols: usize,
    pub x: usize,
    pub y: usize,
    pub u: usize,
    pub v: usize,
    pub flag: Option<(usize, FlagKind)>,
    pub mask: Option<usize>,
    pub extras: Vec<(usize, String)>,
    /// Unit text of each column, if the header gave one.
    pub units: Vec<Option<String>>,
}

/// Split a column title into name and unit: `X mm`, `x [m]`, `Vector type [-]` (spec piv.md 2.3, 2.6).
pub fn split_name_unit(raw: &str) -> (String, Option<String>) {
    let raw = raw.trim();
    if let Some((name, rest)) = raw.split_once('[') {
        let unit = rest.trim_end().trim_end_matches(']').trim();
        return (name.trim().to_string(), Some(unit.to_string()));
    }
    match raw.split_once(char::is_whitespace) {
        Some((name, unit)) => (name.to_string(), Some(unit.trim().to_string())),
        None => (raw.to_string(), None),
    }
}

/// Column titles written as `name [unit]` with any separator (PIVlab header, spec piv.md 2.6).
pub fn bracket_titles(line: &str) -> Vec<String> {
    line.split_inclusive(']')
        .map(|t| t.trim_start_matches([',', ';', '\t', ' ', '#']).trim())
        .filter(|t| t.contains('['))
        .map(str::to_string)
        .collect()
}

impl Layout {
    /// Roles from column titles, case-insensitive (spec piv.md 2.7).
    pub fn from_titles(titles: &[String], file: &str, line: usize) -> Result<Self, PivError> {
        let (mut x, mut y, mut u, mut v, mut flag, mut mask) = (None, None, None, None, None, None);
        let mut extras = Vec::new();
        let mut units = Vec::new();
        for (i, t) in titles.iter().enumerate() {
            let (name, unit) = split_name_unit(t);
            units.push(unit.filter(|s| !s.is_empty() && s != "-"));
            let lower = name.to_ascii_lowercase();
            match lower.as_str() {
                "x" => x = Some(i),
                "y" => y = Some(i),
                "u" | "vx" | "velocity_u" => u = Some(i),
                "v" | "vy" | "velocity_v" => v = Some(i),
                "chc" => flag = Some((i, FlagKind::Chc)),
                "isnan" | "isnan?" => flag = Some((i, FlagKind::IsNan)),
                "isvalid" => flag = Some((i, FlagKind::IsValid)),
                "vector type" | "typevector" => flag = Some((i, FlagKind::TypeVector)),
                "flags" => flag = Some((i, FlagKind::OpenPiv)),
                "mask" => mask = Some(i),
                _ => extras.push((i, lower)),
            }
        }
        let need = |c: Option<usize>, n: &str| {
            c.ok_or_else(|| PivError::line(file, line, format!("no '{n}' column in the header")))
        };
        Ok(Self {
            ncols: titles.len(),
            x: need(x, "x")?,
            y: need(y, "y")?,
            u: need(u, "u")?,
            v: need(v, "v")?,
            flag,
            mask,
            extras,
            units,
        })
    }

    /// Unit text of the x and u columns, if given.
    pub fn xu_units(&self) -> (Option<&str>, Option<&str>) {
        (self.units[self.x].as_deref(), self.units[self.u].as_deref())
    }
}

/// Rows as read, in file order, before the grid is built (spec piv.md 2.1).
#[derive(Debug, Default)]
pub struct Rows {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub flag: Vec<i32>,
    /// The format's own flag says valid (finiteness etc. is checked later).
    pub flag_ok: Vec<bool>,
    pub line: Vec<usize>,
    pub extra: Vec<(String, Vec<f64>)>,
}

impl Rows {
    /// Empty table for `layout`.
    pub fn new(layout: &Layout) -> Self {
        Self {
            extra: layout
                .extras
                .iter()
                .map(|(_, n)| (n.clone(), Vec::new()))
                .collect(),
            ..Self::default()
        }
    }

    /// Append one row of `layout.ncols` values read at `line` (spec piv.md 2.2–2.7).
    pub fn push(
        &mut self,
        layout: &Layout,
        vals: &[f64],
        keep_interpolated: bool,
        file: &str,
        line: usize,
    ) -> Result<(), PivError> {
        if vals.len() != layout.ncols {
            return Err(PivError::line(
                file,
                line,
                format!("expected {} columns, got {}", layout.ncols, vals.len()),
            ));
        }
        let code = layout.flag.map_or(0.0, |(i, _)| vals[i]);
        let masked = layout.mask.is_some_and(|i| vals[i] != 0.0);
        let ok = match layout.flag.map(|(_, k)| k) {
            None => true,
            Some(FlagKind::Chc) => code > 0.0,
            Some(FlagKind::IsNan) => code == 0.0,
            Some(FlagKind::IsValid) => code != 0.0,
            Some(FlagKind::TypeVector) => code != 0.0 && (keep_interpolated || code != 2.0),
            Some(FlagKind::OpenPiv) => code != 1.0 && (keep_interpolated || code != 2.0),
        };
        self.x.push(vals[layout.x]);
        self.y.push(vals[layout.y]);
        self.u.push(vals[layout.u]);
        self.v.push(vals[layout.v]);
        self.flag.push(code as i32 + if masked { 10 } else { 0 });
        self.flag_ok.push(ok && !masked);
        self.line.push(line);
        for ((i, _), (_, col)) in layout.extras.iter().zip(self.extra.iter_mut()) {
            col.push(vals[*i]);
        }
        Ok(())
    }
}

/// Rows whose layout is fixed by the titles chosen at the first data row (spec piv.md 2.2, 2.4, 2.6).
#[derive(Debug, Default)]
pub struct Table {
    state: Option<(Layout, Rows)>,
}

impl Table {
    /// Push a row; `titles(ncols)` names the columns when this is the first row.
    pub fn push(
        &mut self,
        vals: &[f64],
        keep_interpolated: bool,
        file: &str,
        line: usize,
        titles: impl FnOnce(usize) -> Result<Vec<String>, PivError>,
    ) -> Result<(), PivError> {
        let (layout, rows) = match &mut self.state {
            Some(s) => s,
            None => {
                let layout = Layout::from_titles(&titles(vals.len())?, file, line)?;
                let rows = Rows::new(&layout);
                self.state.insert((layout, rows))
            }
        };
        rows.push(layout, vals, keep_interpolated, file, line)
    }

    /// The layout and rows, or an error if there was no data.
    pub fn finish(self, file: &str) -> Result<(Layout, Rows), PivError> {
        self.state
            .ok_or_else(|| PivError::file(file, "no data rows"))
    }
}
