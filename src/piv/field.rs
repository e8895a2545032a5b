//! The canonical PIV field every reader produces (spec piv.md 2.1).

use serde::Serialize;
use std::collections::BTreeMap;

/// Length unit of the coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LengthUnit {
    Metre,
    Pixel,
}

/// Velocity unit of u, v.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum VelocityUnit {
    MetrePerSecond,
    PixelPerFrame,
    /// Pixels per pulse separation `dt_s` (Insight "U pixel" with TimeUnit="deltaT").
    PixelPerDeltaT {
        dt_s: f64,
    },
}

/// Where a field came from.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SourceInfo {
    /// Format name as `--format` spells it (openpiv, insight, davis, pivlab, pivlab-mat, tecplot, canonical, ...).
    pub format: String,
    pub path: String,
    /// Header lines as read (without the data).
    pub header: Vec<String>,
    /// Auxiliary key/values (DATASETAUXDATA, DaVis header items, MAT scalars, ...).
    pub aux: BTreeMap<String, String>,
    /// True when the source was y-down and the reader flipped y and v.
    pub y_flipped: bool,
    /// Frame number (from the file name or the file), if known.
    pub frame: Option<u64>,
}

/// One PIV frame on a rectilinear grid, y up (right-handed), SI or pixel units.
#[derive(Clone, Debug, Serialize)]
pub struct PivField {
    /// nx, strictly ascending.
    pub x: Vec<f64>,
    /// ny, strictly ascending; right-handed (y up).
    pub y: Vec<f64>,
    /// ny*nx, row-major iy*nx+ix (NaN allowed in memory only).
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Format flag says valid AND u, v finite (AND not masked).
    pub valid: Vec<bool>,
    /// Raw code: Insight CHC, OpenPIV flags + 10*mask, PIVlab typevector, DaVis 0/1 ...
    pub flag: Vec<i32>,
    pub length: LengthUnit,
    pub velocity: VelocityUnit,
    /// Acquisition time of the frame (pulse-pair centre) if known.
    pub time_s: Option<f64>,
    /// Insight MicrosecondsPerDeltaT, DaVis FrameDt (seconds).
    pub pulse_dt_s: Option<f64>,
    /// Other per-node columns: s2n, uncertainty, PIVlab derivatives ... (ny*nx each).
    pub extra: BTreeMap<String, Vec<f64>>,
    pub source: SourceInfo,
}

impl PivField {
    /// Frames (zones, cells) in the file this one came from, as its reader found them.
    pub fn frames_in_file(&self) -> usize {
        ["zones", "frames"]
            .iter()
            .find_map(|k| self.source.aux.get(*k)?.parse().ok())
            .unwrap_or(1)
    }

    pub fn nx(&self) -> usize {
        self.x.len()
    }
    pub fn ny(&self) -> usize {
        self.y.len()
    }
    /// Index of node (ix, iy).
    #[inline]
    pub fn at(&self, ix: usize, iy: usize) -> usize {
        iy * self.x.len() + ix
    }
}
