//! Test writers for the round trips of spec piv.md 7 B (one per reader layout).

use crate::piv::field::{LengthUnit, PivField, VelocityUnit};
use std::fmt::Write;

/// A file layout to write (spec piv.md 7 B).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Writer {
    /// OpenPIV old form `x y u v s2n`, `%.4f`, invalid as `nan` (spec piv.md 2.2).
    OpenPiv5,
    /// OpenPIV `tools.save` form, `%.4e`, tabs, flags/mask (spec piv.md 2.2).
    OpenPiv6,
    /// TSI Insight `.vec`: mm, m/s, `%.6f`, CHC (spec piv.md 2.3).
    Insight,
    /// DaVis ASCII: mm, m/s, 6 significant digits, decimal commas, masked zeros (spec piv.md 2.4).
    Davis,
    /// PIVlab ASCII: CRLF, 3 header lines, column-major (y fastest), 10 digits, NaN (spec piv.md 2.6).
    Pivlab,
    /// Tecplot POINT zone, `%.6e` (spec piv.md 2.7).
    TecplotPoint,
    /// Tecplot BLOCK zone, `%.6e` (spec piv.md 2.7).
    TecplotBlock,
    /// The canonical interchange format, shortest round-trip floats (spec piv.md 5.2).
    Canonical,
}

/// How numbers are printed (spec piv.md 7 B: "≤ 0.5 ulp of the written precision").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Precision {
    /// `%.Nf`.
    Fixed(u32),
    /// `%.Ne`.
    Sci(u32),
    /// `%.Ng`: N significant digits.
    Sig(u32),
    /// Shortest round-trip representation.
    Exact,
}

impl Precision {
    /// Half a unit in the last written place of `v` (spec piv.md 7 B).
    pub fn half_ulp(self, v: f64) -> f64 {
        let e = if v == 0.0 {
            0.0
        } else {
            v.abs().log10().floor()
        };
        match self {
            Self::Fixed(d) => 0.5 * 10f64.powi(-(d as i32)),
            Self::Sci(d) => 0.5 * 10f64.powf(e - f64::from(d)),
            Self::Sig(d) => 0.5 * 10f64.powf(e - f64::from(d) + 1.0),
            Self::Exact => 0.0,
        }
    }

    /// Format `v` (NaN as `nan`; `Sig` drops trailing zeros like `%g`).
    pub fn format(self, v: f64) -> String {
        if !v.is_finite() {
            return if v.is_nan() {
                "nan".into()
            } else {
                format!("{v}")
            };
        }
        match self {
            Self::Fixed(d) => format!("{v:.*}", d as usize),
            Self::Sci(d) => c_exponent(&format!("{v:.*e}", d as usize)),
            Self::Sig(d) => {
                let e = if v == 0.0 {
                    0
                } else {
                    v.abs().log10().floor() as i32
                };
                let s = format!("{v:.*}", (i64::from(d) - 1 - i64::from(e)).max(0) as usize);
                if s.contains('.') {
                    s.trim_end_matches('0').trim_end_matches('.').into()
                } else {
                    s
                }
            }
            Self::Exact => format!("{v:e}"),
        }
    }
}

/// Rust's `1.5e-3` → C's `1.5e-03`.
fn c_exponent(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) => {
            let (sign, digits) = e.strip_prefix('-').map_or(("+", e), |d| ("-", d));
            format!("{m}e{sign}{digits:0>2}")
        }
        None => s.into(),
    }
}

/// Node indices in file order: image rows top first, x fastest or (PIVlab) y fastest.
fn order(f: &PivField, y_fastest: bool) -> Vec<usize> {
    let (nx, ny) = (f.nx(), f.ny());
    let mut out = Vec::with_capacity(nx * ny);
    if y_fastest {
        (0..nx).for_each(|ix| (0..ny).rev().for_each(|iy| out.push(f.at(ix, iy))));
    } else {
        (0..ny)
            .rev()
            .for_each(|iy| (0..nx).for_each(|ix| out.push(f.at(ix, iy))));
    }
    out
}

fn length_name(f: &PivField, mm: bool) -> (&'static str, f64) {
    match (f.length, mm) {
        (LengthUnit::Metre, true) => ("mm", 1e3),
        (LengthUnit::Metre, false) => ("m", 1.0),
        (LengthUnit::Pixel, _) => ("px", 1.0),
    }
}

fn velocity_name(f: &PivField) -> &'static str {
    match f.velocity {
        VelocityUnit::MetrePerSecond => "m/s",
        VelocityUnit::PixelPerFrame => "px/frame",
        VelocityUnit::PixelPerDeltaT { .. } => "px/deltaT",
    }
}

/// One node as written: x, y, u, v in file units and orientation.
struct Node {
    x: f64,
    y: f64,
    u: f64,
    v: f64,
    valid: bool,
}

impl Writer {
    /// The precision this writer prints with (spec piv.md 7 B).
    pub fn precision(self) -> Precision {
        match self {
            Self::OpenPiv5 => Precision::Fixed(4),
            Self::OpenPiv6 => Precision::Sci(4),
            Self::Insight => Precision::Fixed(6),
            Self::Davis => Precision::Sig(6),
            Self::Pivlab => Precision::Sig(10),
            Self::TecplotPoint | Self::TecplotBlock => Precision::Sci(6),
            Self::Canonical => Precision::Exact,
        }
    }

    /// Whether the writer prints lengths in mm (Insight, DaVis) (spec piv.md 2.3, 2.4).
    pub fn writes_mm(self) -> bool {
        matches!(self, Self::Insight | Self::Davis)
    }

    /// The field as file text; `y_down` writes image convention (`y → −y`, `v → −v`) (spec piv.md 7 B).
    pub fn write(self, f: &PivField, y_down: bool) -> String {
        let (lname, lf) = length_name(f, self.writes_mm());
        let vname = velocity_name(f);
        let s = if y_down { -1.0 } else { 1.0 };
        let nodes: Vec<Node> = order(f, self == Self::Pivlab)
            .into_iter()
            .map(|k| {
                let (ix, iy) = (k % f.nx(), k / f.nx());
                Node {
                    x: f.x[ix] * lf,
                    y: s * f.y[iy] * lf,
                    u: f.u[k],
                    v: s * f.v[k],
                    valid: f.valid[k],
                }
            })
            .collect();
        let p = self.precision();
        let mut out = String::new();
        match self {
            Self::OpenPiv5 => {
                let s2n = f.extra.get("s2n");
                for (n, k) in nodes.iter().zip(order(f, false)) {
                    let (u, v) = if n.valid {
                        (n.u, n.v)
                    } else {
                        (f64::NAN, f64::NAN)
                    };
                    let q = s2n.map_or(0.0, |c| c[k]);
                    let cells = [n.x, n.y, u, v, q].map(|c| p.format(c));
                    let _ = writeln!(out, "{}", cells.join(" "));
                }
            }
            Self::OpenPiv6 | Self::Canonical => {
                if self == Self::Canonical {
                    let _ = writeln!(
                        out,
                        "# undulate-piv 1\n# length_unit {lname}\n# velocity_unit {vname}"
                    );
                    let _ = writeln!(out, "# y_axis {}", if y_down { "down" } else { "up" });
                    let keys = [
                        ("time_s", f.time_s),
                        ("frame", f.source.frame.map(|v| v as f64)),
                    ];
                    let dt = match f.velocity {
                        VelocityUnit::PixelPerDeltaT { dt_s } => Some(dt_s),
                        _ => f.pulse_dt_s,
                    };
                    for (k, v) in keys.into_iter().chain([("pulse_dt_s", dt)]) {
                        if let Some(v) = v {
                            let _ = writeln!(out, "# {k} {v:e}");
                        }
                    }
                }
                let _ = writeln!(out, "# x\ty\tu\tv\tflags\tmask");
                for n in &nodes {
                    // OpenPIV writes masked arrays filled with 0 (NaN stays NaN).
                    let fill = |c: f64| {
                        if n.valid || c.is_nan() || self == Self::Canonical {
                            c
                        } else {
                            0.0
                        }
                    };
                    let flags = if n.valid { 0.0 } else { 1.0 };
                    let cells = [n.x, n.y, fill(n.u), fill(n.v), flags, 0.0].map(|c| p.format(c));
                    let _ = writeln!(out, "{}", cells.join("\t"));
                }
            }
            Self::Insight => {
                let lu = if lname == "px" { "pixel" } else { lname };
                let vu = if vname == "m/s" { "m/s" } else { "pixel" };
                let _ = write!(
                    out,
                    "TITLE=\"undulate\" VARIABLES=\"X {lu}\", \"Y {lu}\", \"U {vu}\", \"V {vu}\", \"CHC\", DATASETAUXDATA Application=\"PIV\""
                );
                if let Some(dt) = f.pulse_dt_s {
                    let _ = write!(
                        out,
                        " DATASETAUXDATA MicrosecondsPerDeltaT=\"{:.6}\"",
                        dt * 1e6
                    );
                }
                if matches!(f.velocity, VelocityUnit::PixelPerDeltaT { .. }) {
                    out.push_str(" DATASETAUXDATA TimeUnit=\"deltaT\"");
                }
                let _ = writeln!(out, " ZONE I={}, J={}, F=POINT", f.nx(), f.ny());
                for n in &nodes {
                    let (u, v, chc) = if n.valid {
                        (n.u, n.v, "1")
                    } else {
                        (0.0, -0.0, "-1")
                    };
                    let cells = [n.x, n.y, u, v].map(|c| p.format(c));
                    let _ = writeln!(out, "{}, {chc}", cells.join(", "));
                }
            }
            Self::Davis => {
                let _ = writeln!(
                    out,
                    "#DaVis 8.1.6 2D-vector 32 {} {} \"position\" \"{lname}\" \"position\" \"{lname}\" \"velocity\" \"{vname}\"",
                    f.nx(),
                    f.ny()
                );
                for n in &nodes {
                    let (u, v) = if n.valid { (n.u, n.v) } else { (0.0, -0.0) };
                    let cells = [n.x, n.y, u, v].map(|c| p.format(c).replace('.', ","));
                    let _ = writeln!(out, "{}", cells.join("\t"));
                }
            }
            Self::Pivlab => {
                out.push_str("PIVlab, ASCII chart output - 13-Dec-2026\r\n");
                out.push_str("FRAME: 1, filenames: a.tif & b.tif, conversion factor xy (px -> m): 1, conversion factor uv (px/frame -> m/s): 1\r\n");
                let _ = write!(
                    out,
                    "x [{lname}],y [{lname}],u [{vname}],v [{vname}],Vector type [-]\r\n"
                );
                for n in &nodes {
                    let (u, v, tv) = if n.valid {
                        (n.u, n.v, 1.0)
                    } else {
                        (f64::NAN, f64::NAN, 0.0)
                    };
                    let cells = [n.x, n.y, u, v, tv].map(|c| p.format(c).replace("nan", "NaN"));
                    let _ = write!(out, "{}\r\n", cells.join(","));
                }
            }
            Self::TecplotPoint | Self::TecplotBlock => {
                let pack = if self == Self::TecplotBlock {
                    "BLOCK"
                } else {
                    "POINT"
                };
                let _ = writeln!(out, "TITLE = \"undulate\"");
                let _ = writeln!(
                    out,
                    "VARIABLES = \"x [{lname}]\", \"y [{lname}]\",\n  \"u [{vname}]\", \"v [{vname}]\", \"isValid\""
                );
                let _ = writeln!(
                    out,
                    "ZONE T=\"frame\", I={}, J={}, DATAPACKING={pack}",
                    f.nx(),
                    f.ny()
                );
                let cols = |n: &Node| {
                    let (u, v) = if n.valid { (n.u, n.v) } else { (0.0, 0.0) };
                    [n.x, n.y, u, v, f64::from(u8::from(n.valid))]
                };
                if self == Self::TecplotPoint {
                    for n in &nodes {
                        let _ = writeln!(out, "{}", cols(n).map(|c| p.format(c)).join(" "));
                    }
                } else {
                    for c in 0..5 {
                        let vals: Vec<String> =
                            nodes.iter().map(|n| p.format(cols(n)[c])).collect();
                        vals.chunks(6).for_each(|ch| {
                            let _ = writeln!(out, "{}", ch.join(" "));
                        });
                    }
                }
            }
        }
        out
    }
}
