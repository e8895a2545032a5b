//! Format detection by content and the common entry point `read` (spec piv.md 2.10).

mod canonical;
mod davis;
mod grid;
#[cfg(feature = "hdf5")]
mod hdf5;
mod insight;
mod openpiv;
mod pivlab;
mod table;
mod tecplot;
mod text;
mod units;

use grid::Meta;

use crate::piv::error::PivError;
use crate::piv::field::{LengthUnit, PivField, SourceInfo, VelocityUnit};
use std::path::Path;

/// A PIV file format, spelled as `--format` takes it (spec piv.md 2.10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// OpenPIV text, 4–6 columns (spec piv.md 2.2).
    Openpiv,
    /// TSI Insight `.vec` (spec piv.md 2.3).
    Insight,
    /// LaVision DaVis ASCII (spec piv.md 2.4).
    Davis,
    /// PIVlab ASCII chart output (spec piv.md 2.6).
    Pivlab,
    /// PIVlab Tecplot export (spec piv.md 2.6).
    PivlabTecplot,
    /// PIVlab MAT v5 single-frame export (spec piv.md 2.6).
    PivlabMat,
    /// Generic Tecplot ASCII, POINT or BLOCK (spec piv.md 2.7).
    Tecplot,
    /// HDF5: MAT 7.3 or netCDF-4 (spec piv.md 2.8).
    Hdf5,
    /// The converter's interchange format (spec piv.md 5.2).
    Canonical,
}

impl Format {
    /// The `--format` spelling (spec piv.md 2.10).
    pub fn name(self) -> &'static str {
        match self {
            Self::Openpiv => "openpiv",
            Self::Insight => "insight",
            Self::Davis => "davis",
            Self::Pivlab => "pivlab",
            Self::PivlabTecplot => "pivlab-tecplot",
            Self::PivlabMat => "pivlab-mat",
            Self::Tecplot => "tecplot",
            Self::Hdf5 => "hdf5",
            Self::Canonical => "canonical",
        }
    }

    /// Parse a `--format` value (spec piv.md 2.10).
    pub fn from_name(name: &str) -> Option<Self> {
        [
            Self::Openpiv,
            Self::Insight,
            Self::Davis,
            Self::Pivlab,
            Self::PivlabTecplot,
            Self::PivlabMat,
            Self::Tecplot,
            Self::Hdf5,
            Self::Canonical,
        ]
        .into_iter()
        .find(|f| f.name() == name)
    }

    /// Whether the format is image-convention (y down) unless told otherwise (spec piv.md 2.6).
    fn y_down_default(self) -> bool {
        matches!(self, Self::Pivlab | Self::PivlabTecplot | Self::PivlabMat)
    }
}

/// Reader options, the `--…` flags of spec piv.md 2.10.
#[derive(Clone, Debug)]
pub struct ReadOptions {
    pub format: Option<Format>,
    /// None = the format's default (PIVlab y-down, others y-up).
    pub y_down: Option<bool>,
    /// None = the format's default (on for DaVis).
    pub zero_is_invalid: Option<bool>,
    /// Keep interpolated vectors (OpenPIV flag 2, PIVlab typevector 2) valid; default on.
    pub keep_interpolated: bool,
    /// Pixel size in metres (used by `PivField::to_si`).
    pub px_size: Option<f64>,
    /// Time between frames in seconds (px/frame and m/frame velocities).
    pub frame_dt: Option<f64>,
    /// Pulse separation in seconds, overrides the file's.
    pub pulse_dt: Option<f64>,
    /// Zone/frame index (0-based) in multi-frame files.
    pub frame: Option<usize>,
    /// |u|, |v| above this are invalid sentinels; None = 9e9.
    pub invalid_above: Option<f64>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            format: None,
            y_down: None,
            zero_is_invalid: None,
            keep_interpolated: true,
            px_size: None,
            frame_dt: None,
            pulse_dt: None,
            frame: None,
            invalid_above: None,
        }
    }
}

/// A file being read: its display name, raw bytes and options.
struct Input<'a> {
    name: String,
    path: &'a Path,
    bytes: Vec<u8>,
    opts: &'a ReadOptions,
    format: Format,
}

impl Input<'_> {
    /// The content as text (lossy UTF-8: Insight titles may hold any bytes).
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.bytes).into_owned()
    }

    /// Error for this file as a whole.
    fn err(&self, msg: impl Into<String>) -> PivError {
        PivError::file(&self.name, msg)
    }

    /// Error at a line of this file.
    fn err_at(&self, line: usize, msg: impl Into<String>) -> PivError {
        PivError::line(&self.name, line, msg)
    }

    /// Reject `--frame N > 0` for a single-frame file.
    fn single_frame(&self) -> Result<(), PivError> {
        match self.opts.frame {
            Some(f) if f > 0 => Err(self.err(format!("--frame {f}: the file holds one frame"))),
            _ => Ok(()),
        }
    }

    /// Metadata with the format's defaults and the options applied (spec piv.md 2.10).
    fn meta(&self, header: Vec<String>) -> Meta {
        let o = self.opts;
        Meta {
            length: LengthUnit::Pixel,
            length_factor: 1.0,
            velocity: VelocityUnit::PixelPerFrame,
            velocity_factor: 1.0,
            y_down: o.y_down.unwrap_or(self.format.y_down_default()),
            zero_is_invalid: o.zero_is_invalid.unwrap_or(self.format == Format::Davis),
            invalid_above: o.invalid_above.unwrap_or(9e9),
            time_s: None,
            pulse_dt_s: o.pulse_dt,
            source: SourceInfo {
                format: self.format.name().into(),
                path: self.name.clone(),
                header,
                frame: self.path.to_str().and_then(frame_from_name),
                ..SourceInfo::default()
            },
        }
    }

    /// Set length and velocity units from header unit strings (spec piv.md 2.1).
    fn set_units(&self, meta: &mut Meta, length: &str, velocity: &str) -> Result<(), PivError> {
        let (l, lf) = units::length(length).map_err(|m| self.err(m))?;
        let (v, vf) = units::velocity(velocity, meta.pulse_dt_s, self.opts.frame_dt)
            .map_err(|m| self.err(m))?;
        meta.source
            .aux
            .insert("file_length_unit".into(), length.into());
        meta.source
            .aux
            .insert("file_velocity_unit".into(), velocity.into());
        (
            meta.length,
            meta.length_factor,
            meta.velocity,
            meta.velocity_factor,
        ) = (l, lf, v, vf);
        Ok(())
    }
}

/// Frame number from names like `Run000001`, `day2a005000.T000…`, `B00001`; `path` may be a
/// Windows path (Insight TITLE) (spec piv.md 2.3, 2.9).
fn frame_from_name(path: &str) -> Option<u64> {
    let stem = path.rsplit(['/', '\\']).next()?.split('.').next()?;
    let digits: String = stem
        .chars()
        .rev()
        .take_while(char::is_ascii_digit)
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    digits.parse().ok()
}

const HDF5_MAGIC: &[u8] = b"\x89HDF\r\n\x1a\n";

/// Detect the format by content, suffix only for LaVision binaries (spec piv.md 2.10).
pub fn detect(path: &Path, bytes: &[u8]) -> Result<Format, PivError> {
    let name = path.display().to_string();
    if bytes.starts_with(b"MATLAB 5.0 MAT-file") {
        return Ok(Format::PivlabMat);
    }
    let hdf5_at = |off: usize| bytes.get(off..off + 8) == Some(HDF5_MAGIC);
    if hdf5_at(0) || (9..=20).any(|k| hdf5_at(1 << k)) {
        return Ok(Format::Hdf5);
    }
    if bytes.starts_with(b"CDF\x01") || bytes.starts_with(b"CDF\x02") {
        return Err(PivError::file(
            &name,
            "netCDF classic (CDF-1/2) is not supported; write netCDF-4",
        ));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if matches!(ext.as_str(), "vc7" | "im7" | "imx" | "set") {
        return Err(PivError::file(
            &name,
            "LaVision binary: convert with tools/piv_convert.py (pip install lvpyio)",
        ));
    }
    let text = String::from_utf8_lossy(bytes.get(..8192).unwrap_or(bytes));
    let mut lines = text::lines(&text).filter(|(_, l)| !l.is_empty());
    let Some((_, first)) = lines.next() else {
        return Err(PivError::file(&name, "empty file"));
    };
    let upper = first.to_ascii_uppercase();
    Ok(if first.starts_with("# undulate-piv") {
        Format::Canonical
    } else if first.starts_with("#DaVis") {
        Format::Davis
    } else if upper.starts_with("TITLE") && upper.contains("ZONE") {
        Format::Insight
    } else if first.starts_with("PIVlab, ASCII chart output") || first.starts_with("x [") {
        Format::Pivlab
    } else if first.starts_with("# PIVlab by") {
        Format::PivlabTecplot
    } else if ["TITLE", "VARIABLES", "ZONE"]
        .iter()
        .any(|k| upper.starts_with(k))
    {
        Format::Tecplot
    } else if first.starts_with('#') || text::is_numeric_start(first) {
        Format::Openpiv
    } else {
        return Err(PivError::file(
            &name,
            format!("unknown PIV format (first line '{first}')"),
        ));
    })
}

/// Read one PIV frame in canonical orientation (spec piv.md 2.1, 2.10).
pub fn read(path: &Path, opts: &ReadOptions) -> Result<PivField, PivError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| PivError::Io {
        file: name.clone(),
        source,
    })?;
    let format = match opts.format {
        Some(f) => f,
        None => detect(path, &bytes)?,
    };
    let input = Input {
        name,
        path,
        bytes,
        opts,
        format,
    };
    match format {
        Format::Openpiv => openpiv::read(&input),
        Format::Canonical => canonical::read(&input),
        Format::Insight | Format::Tecplot | Format::PivlabTecplot => tecplot::read(&input),
        Format::Davis => davis::read(&input),
        Format::Pivlab => pivlab::read_ascii(&input),
        Format::PivlabMat => pivlab::read_mat(&input),
        #[cfg(feature = "hdf5")]
        Format::Hdf5 => hdf5::read(&input),
        #[cfg(not(feature = "hdf5"))]
        Format::Hdf5 => Err(input.err(
            "HDF5 (MAT 7.3 / netCDF-4) needs the cargo feature `hdf5` (or export MAT v5 / ASCII)",
        )),
    }
}
