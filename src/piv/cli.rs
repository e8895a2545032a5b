//! The `undulate piv` commands: inspect, convert and compare (spec piv.md 6). Every input a
//! user types is checked; a bad one is one line naming the file, line or flag ([`InputError`],
//! exit code 2).

use super::compare::{self, ModelOnGrid, Settings};
use super::grid::VectorField;
use super::map::{Direction, Flow, Mapping, Origin};
use super::median::{self, MedianReport, MedianTest};
use super::phase::{N_MIN, bin_of, phase_at, phase_average, up_crossings, variability};
use super::report::{BinRow, PhaseBinsFile};
use super::write::Writer;
use super::{Format, PivField, ReadOptions, read};
use crate::field::output::Field;
use crate::field::{FrameKind, Snapshot, StepSelector};
use crate::record::reader::{ReadError, Recording};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A mistake in what the user typed or gave: exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

fn input<E: std::fmt::Display>(e: E) -> anyhow::Error {
    InputError(e.to_string()).into()
}

/// How the PIV files are read (the flags shared by every `piv` command).
#[derive(clap::Args, Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct ReadArgs {
    /// File format [default: detected from the content].
    #[arg(long)]
    pub format: Option<String>,
    /// The file is in image convention (y down): flip y and v.
    #[arg(long, conflicts_with = "y_up")]
    pub y_down: bool,
    /// The file is y up (overrides a format's y-down default, e.g. PIVlab).
    #[arg(long)]
    pub y_up: bool,
    /// Pixel size in m, for files in pixels.
    #[arg(long, value_name = "M")]
    pub px_size: Option<f64>,
    /// Time between frames in s, for velocities in px/frame.
    #[arg(long, value_name = "S")]
    pub frame_dt: Option<f64>,
    /// Keep exact-zero vectors valid (DaVis writes masked vectors as zeros).
    #[arg(long)]
    pub keep_zeros: bool,
    /// Frame (zone, cell) index in multi-frame files, 0 the first.
    #[arg(long)]
    pub piv_frame: Option<usize>,
}

impl ReadArgs {
    fn options(&self) -> anyhow::Result<ReadOptions> {
        let format = match &self.format {
            None => None,
            Some(f) => Some(Format::from_name(f).ok_or_else(|| {
                input(format!(
                    "--format {f}: allowed openpiv, insight, davis, pivlab, pivlab-tecplot, pivlab-mat, tecplot, hdf5, canonical"
                ))
            })?),
        };
        for (flag, v) in [("--px-size", self.px_size), ("--frame-dt", self.frame_dt)] {
            if v.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
                return Err(input(format!("{flag}: must be a positive number")));
            }
        }
        Ok(ReadOptions {
            format,
            y_down: (self.y_down || self.y_up).then_some(self.y_down),
            zero_is_invalid: self.keep_zeros.then_some(false),
            px_size: self.px_size,
            frame_dt: self.frame_dt,
            frame: self.piv_frame,
            ..ReadOptions::default()
        })
    }

    /// Reads `path` and converts it to SI when asked to (or when it is already in m).
    fn read(&self, path: &Path, si: bool) -> anyhow::Result<PivField> {
        self.read_frame(path, self.piv_frame, si)
    }

    /// Reads frame `frame` of `path` (None: the first), SI as for [`ReadArgs::read`].
    fn read_frame(&self, path: &Path, frame: Option<usize>, si: bool) -> anyhow::Result<PivField> {
        let opts = ReadOptions {
            frame,
            ..self.options()?
        };
        let mut f = read(path, &opts).map_err(input)?;
        if si {
            f.to_si(self.px_size, self.frame_dt).map_err(input)?;
        }
        Ok(f)
    }
}

/// `undulate piv ...`
#[derive(clap::Subcommand)]
pub enum PivCommand {
    /// Describe PIV files: format, grid, spacing, units, y direction, valid vectors, flags.
    Inspect {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        #[command(flatten)]
        read: ReadArgs,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Rewrite a PIV file as OpenPIV text or undulate's canonical text format.
    Convert {
        file: PathBuf,
        /// Output format.
        #[arg(long, value_parser = ["openpiv", "canonical"])]
        to: String,
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        read: ReadArgs,
    },
    /// Compare a recording's flow field with PIV measurements (averaged when several).
    Compare(Box<CompareArgs>),
}

/// How a PIV field is placed in the simulation (spec 3.6): the flags `piv compare` and
/// `field --like` share.
#[derive(clap::Args, Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct MapArgs {
    /// The experiment's body length (or chord), m.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub length: Option<f64>,
    /// The experiment's swimming (or flume) speed, m/s.
    #[arg(long, value_name = "M/S", allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Flume (fish holding station in a stream) or still water (free swimming).
    #[arg(long, value_enum)]
    pub flow: Option<Flow>,
    /// Swimming direction in the PIV image, tail to nose: -x, +x, -y, +y or degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub direction: Option<String>,
    /// The PIV image is mirrored with respect to the simulation.
    #[arg(long)]
    pub mirror: bool,
    /// The body point the PIV point --at is.
    #[arg(long, value_enum)]
    pub origin: Option<Origin>,
    /// PIV coordinates of the reference point, X,Y in m.
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y")]
    pub at: Option<String>,
}

impl MapArgs {
    /// The mapping the flags describe; a missing or bad one is an [`InputError`] naming it.
    pub fn mapping(&self) -> anyhow::Result<Mapping> {
        Ok(Mapping {
            length: positive("length", self.length)?,
            speed: positive("speed", self.speed)?,
            direction: self
                .direction
                .as_deref()
                .unwrap_or("-x")
                .parse::<Direction>()
                .map_err(|e| input(format!("--direction {e}")))?,
            mirror: self.mirror,
            origin: self.origin.unwrap_or(Origin::Nose),
            at: pair(
                "at",
                self.at.as_deref().ok_or_else(|| {
                    input("--at X,Y is required: where the --origin point of the body is in the PIV image (m)")
                })?,
            )?,
            flow: self
                .flow
                .ok_or_else(|| input("--flow is required: flume or still"))?,
        })
    }

    /// Fills what the flags left unset from `file` (a `--config`).
    fn or(&mut self, file: MapArgs) {
        self.length = self.length.or(file.length);
        self.speed = self.speed.or(file.speed);
        self.flow = self.flow.or(file.flow);
        self.direction = self.direction.take().or(file.direction);
        self.mirror |= file.mirror;
        self.origin = self.origin.or(file.origin);
        self.at = self.at.take().or(file.at);
    }
}

/// `piv compare`: flags, or the same keys in `--config compare.toml` (flags win).
#[derive(clap::Args, Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct CompareArgs {
    /// The recording (MCAP) to compare.
    #[serde(skip)]
    pub recording: PathBuf,
    /// PIV files, averaged node by node when several (one phase), or binned by phase with
    /// --phase-bins.
    pub files: Vec<PathBuf>,
    /// TOML file with the keys of the flags below (sections [piv], [map], [time], [metrics]
    /// allowed).
    #[arg(long)]
    #[serde(skip)]
    pub config: Option<PathBuf>,
    #[command(flatten)]
    #[serde(skip)]
    pub read: ReadArgs,
    #[command(flatten)]
    #[serde(skip)]
    pub map: MapArgs,
    /// Simulated time to compare at (nearest recorded step).
    #[arg(long, conflicts_with_all = ["phase", "step"], allow_negative_numbers = true)]
    pub time: Option<f64>,
    /// Tail-beat phase to compare at, degrees [0, 360).
    #[arg(long, conflicts_with = "step", allow_negative_numbers = true)]
    pub phase: Option<f64>,
    /// Tail-beat cycle for --phase (0 the first complete one) [default: the last].
    #[arg(long)]
    pub cycle: Option<usize>,
    /// Recorded step to compare at.
    #[arg(long)]
    pub step: Option<u64>,
    /// Compare several frames (zones, cells) of each multi-frame file, each one as if it were
    /// a file of its own: `all`, a range A:B (inclusive, 0 the first) or a list I,J,...
    #[arg(long, value_name = "all|A:B|I,J,...", conflicts_with = "piv_frame")]
    pub piv_frames: Option<String>,
    /// PIV times of the frames (s), one per frame [default: each frame's own time]:
    /// mapped to simulated time through --t0, or to a tail-beat phase through --phase-zero
    /// or --tail-track.
    #[arg(long, allow_hyphen_values = true, value_name = "TAU[,TAU...]")]
    pub piv_time: Option<String>,
    /// TAU0,T0: PIV time TAU0 (s) is simulated time T0; later PIV times scale by
    /// (U_p / L) (l / U).
    #[arg(long, allow_hyphen_values = true, value_name = "TAU0,T0", conflicts_with_all = ["time", "phase", "step"])]
    pub t0: Option<String>,
    /// The experiment's tail-beat phase zeros: PIV times (s, ascending) at which the tail
    /// crosses its mean lateral position upwards (spec 3.5). Each frame's phase is then
    /// matched to the model's.
    #[arg(long, allow_hyphen_values = true, value_name = "TAU1,TAU2,...", conflicts_with_all = ["time", "phase", "step", "t0", "tail_track"])]
    pub phase_zero: Option<String>,
    /// CSV of the experiment's tail track, columns tau (s), x_tail, y_tail (m, PIV axes, y
    /// up): the phase zeros are its up-crossings of the mean lateral position (the
    /// simulation's Z direction under the mapping).
    #[arg(long, value_name = "CSV", conflicts_with_all = ["time", "phase", "step", "t0"])]
    pub tail_track: Option<PathBuf>,
    /// Bin the PIV frames into M equal phase bins and compare each bin's mean with the model
    /// averaged at the same phases (needs --phase-zero or --tail-track).
    #[arg(long, value_name = "M")]
    pub phase_bins: Option<usize>,
    /// A bin's node needs at least this many valid frames [default: 3].
    #[arg(long, value_name = "N")]
    pub n_min: Option<usize>,
    /// The model is averaged over its last K complete tail-beat cycles at each frame's phase
    /// [default: 1, the last complete cycle].
    #[arg(long, value_name = "K")]
    pub model_cycles: Option<usize>,
    /// Frame of the compared velocities [default: lab, the disturbance velocity].
    #[arg(long, value_enum)]
    pub frame: Option<FrameKind>,
    /// Interrogation window of the PIV, m [default: twice the grid spacing].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub window: Option<f64>,
    /// Region of interest in simulation coordinates: X0:X1,Z0:Z1 (body lengths).
    #[arg(long, allow_hyphen_values = true)]
    pub roi: Option<String>,
    /// Nodes closer than this to the body are not compared (body lengths) [default: 0.02].
    #[arg(long, allow_negative_numbers = true)]
    pub body_margin: Option<f64>,
    /// Gamma1/Gamma2 neighbourhood radius in nodes [default: 2].
    #[arg(long)]
    pub gamma_radius: Option<usize>,
    /// Smallest |Gamma1| peak that is a vortex [default: 0.6].
    #[arg(long, allow_negative_numbers = true)]
    pub gamma1_min: Option<f64>,
    /// Same-sign vortices closer than this are matched (body lengths) [default: 0.1].
    #[arg(long, allow_negative_numbers = true)]
    pub match_d: Option<f64>,
    /// Mark outliers of each measured frame invalid first: the normalized median test,
    /// EPS in px of displacement, THRESH the normalized residual [default: 0.1,2].
    #[arg(long, num_args = 0..=1, default_missing_value = "0.1,2", value_name = "EPS,THRESH")]
    pub median_test: Option<String>,
    /// Diagnostic: the translation of the model (within +-MAX body lengths in X and Z) that
    /// maximises RI, reported beside the headline metrics [default MAX: 0.1].
    #[arg(long, num_args = 0..=1, default_missing_value = "0.1", allow_negative_numbers = true, value_name = "MAX")]
    pub fit_offset: Option<f64>,
    /// Output directory [default: <recording>-piv beside the recording].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also save the comparison as Rerun entities under piv/ in this .rrd file.
    #[arg(long)]
    #[serde(skip)]
    pub rrd: Option<PathBuf>,
    /// Also show the comparison in a Rerun viewer (spawned if none is running).
    #[arg(long)]
    #[serde(skip)]
    pub rerun: bool,
}

/// Runs a `piv` command; returns what to print.
pub fn run(cmd: PivCommand) -> anyhow::Result<String> {
    match cmd {
        PivCommand::Inspect { files, read, json } => {
            let mut out = String::new();
            for f in &files {
                let field = read.read(f, false)?;
                let i = super::inspect::Inspection::of(&field);
                if json {
                    out += &serde_json::to_string_pretty(&i)?;
                    out.push('\n');
                } else {
                    out += &format!("{i}\n");
                }
            }
            Ok(out)
        }
        PivCommand::Convert {
            file,
            to,
            out,
            read,
        } => {
            if same_path(&file, &out) {
                return Err(input(format!("--out {}: is the input file", out.display())));
            }
            let field = read.read(&file, false)?;
            let writer = if to == "openpiv" {
                Writer::OpenPiv6
            } else {
                Writer::Canonical
            };
            let tmp = out.with_extension("partial");
            std::fs::write(&tmp, writer.write(&field, false))
                .map_err(|e| input(format!("--out {}: {e}", out.display())))?;
            std::fs::rename(&tmp, &out)?;
            Ok(format!(
                "wrote {} ({}x{} nodes)\n",
                out.display(),
                field.nx(),
                field.ny()
            ))
        }
        PivCommand::Compare(args) => compare_command(*args),
    }
}

fn same_path(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Keys of `--config` that set how the files are read.
const READ_KEYS: [&str; 7] = [
    "format",
    "y-down",
    "y-up",
    "px-size",
    "frame-dt",
    "keep-zeros",
    "piv-frame",
];

/// Keys of `--config` that set the mapping.
const MAP_KEYS: [&str; 7] = [
    "length",
    "speed",
    "flow",
    "direction",
    "mirror",
    "origin",
    "at",
];

/// Reads `--config` and lets the flags override it; paths in the file are relative to it.
fn merged(mut args: CompareArgs) -> anyhow::Result<CompareArgs> {
    let Some(path) = args.config.clone() else {
        return Ok(args);
    };
    let bad = |e: &dyn std::fmt::Display| input(format!("--config {}: {e}", path.display()));
    let text = std::fs::read_to_string(&path).map_err(|e| bad(&e))?;
    let table: toml::Table = text.parse().map_err(|e| bad(&e))?;
    // Sections are for people; the keys are the flags'.
    let (mut read_keys, mut map_keys, mut rest) =
        (toml::Table::new(), toml::Table::new(), toml::Table::new());
    for (k, v) in table {
        let items = match v {
            toml::Value::Table(t) if ["piv", "map", "time", "metrics"].contains(&k.as_str()) => t,
            v => toml::Table::from_iter([(k, v)]),
        };
        for (k, v) in items {
            if READ_KEYS.contains(&k.as_str()) {
                read_keys.insert(k, v);
            } else if MAP_KEYS.contains(&k.as_str()) {
                map_keys.insert(k, v);
            } else {
                rest.insert(k, v);
            }
        }
    }
    let file: CompareArgs = toml::Value::Table(rest).try_into().map_err(|e| bad(&e))?;
    let read: ReadArgs = toml::Value::Table(read_keys)
        .try_into()
        .map_err(|e| bad(&e))?;
    let map: MapArgs = toml::Value::Table(map_keys)
        .try_into()
        .map_err(|e| bad(&e))?;
    args.map.or(map);
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    if args.files.is_empty() {
        args.files = file.files.iter().map(|f| dir.join(f)).collect();
    }
    let r = &mut args.read;
    r.format = r.format.take().or(read.format);
    r.y_down |= read.y_down && !r.y_up;
    r.y_up |= read.y_up && !r.y_down;
    r.px_size = r.px_size.or(read.px_size);
    r.frame_dt = r.frame_dt.or(read.frame_dt);
    r.keep_zeros |= read.keep_zeros;
    r.piv_frame = r.piv_frame.or(read.piv_frame);
    macro_rules! or {
        ($($f:ident),*) => { $( args.$f = args.$f.take().or(file.$f); )* };
    }
    or!(
        time,
        phase,
        cycle,
        step,
        frame,
        window,
        roi,
        body_margin,
        gamma_radius,
        gamma1_min,
        match_d,
        piv_time,
        t0,
        phase_zero,
        phase_bins,
        n_min,
        model_cycles,
        median_test,
        fit_offset,
        out
    );
    if args.tail_track.is_none() {
        args.tail_track = file.tail_track.map(|t| dir.join(t));
    }
    Ok(args)
}

/// A positive finite number or an error naming the flag.
fn positive(flag: &str, v: Option<f64>) -> anyhow::Result<f64> {
    match v {
        Some(v) if v.is_finite() && v > 0.0 => Ok(v),
        Some(v) => Err(input(format!("--{flag} {v}: must be a positive number"))),
        None => Err(input(format!(
            "--{flag} is required (or `{flag} = ...` in --config)"
        ))),
    }
}

/// `a,b` as two finite numbers.
fn pair(flag: &str, s: &str) -> anyhow::Result<[f64; 2]> {
    let v: Vec<f64> = s
        .split(',')
        .filter_map(|t| t.trim().parse().ok())
        .filter(|v: &f64| v.is_finite())
        .collect();
    match v[..] {
        [a, b] => Ok([a, b]),
        _ => Err(input(format!("--{flag} '{s}': expected two numbers X,Y"))),
    }
}

/// The comparison settings the flags give.
fn settings_of(args: &CompareArgs) -> anyhow::Result<Settings> {
    let roi = match &args.roi {
        None => None,
        Some(r) => {
            let g: crate::field::GridSpec = r
                .split(',')
                .map(|a| format!("{a}:1"))
                .collect::<Vec<_>>()
                .join(",")
                .parse()
                .map_err(|e| input(format!("--roi '{r}': {e}")))?;
            Some([
                g.x[0],
                *g.x.last().expect("two"),
                g.z[0],
                *g.z.last().expect("two"),
            ])
        }
    };
    let defaults = Settings::default();
    let settings = Settings {
        frame: args.frame.unwrap_or(FrameKind::Lab),
        window: args
            .window
            .map(|w| positive("window", Some(w)))
            .transpose()?,
        roi,
        body_margin: args.body_margin.map_or(Ok(defaults.body_margin), |m| {
            if m.is_finite() && m >= 0.0 {
                Ok(m)
            } else {
                Err(input("--body-margin: must be >= 0"))
            }
        })?,
        gamma_radius: args.gamma_radius.unwrap_or(defaults.gamma_radius).max(1),
        gamma1_min: args.gamma1_min.unwrap_or(defaults.gamma1_min),
        match_d: args
            .match_d
            .map(|d| positive("match-d", Some(d)))
            .transpose()?
            .unwrap_or(defaults.match_d),
        fit_offset: args
            .fit_offset
            .map(|m| {
                if m.is_finite() && m > 0.0 && m <= 1.0 {
                    Ok(m)
                } else {
                    Err(input(format!(
                        "--fit-offset {m}: allowed range is (0, 1] body lengths"
                    )))
                }
            })
            .transpose()?,
    };
    if !(0.0..=1.0).contains(&settings.gamma1_min) {
        return Err(input("--gamma1-min: allowed range is [0, 1]"));
    }
    Ok(settings)
}

/// `--median-test`: marks each frame's outliers invalid, eps converted from px with the
/// calibration when it is known (spec 6; Westerweel & Scarano 2005).
fn median_test(
    spec: &str,
    read: &ReadArgs,
    files: &[PivField],
    frames: &mut [VectorField],
) -> anyhow::Result<MedianReport> {
    let test: MedianTest = spec.parse().map_err(input)?;
    let mut report = MedianReport {
        test,
        eps_velocity: 0.0,
        eps_basis: String::new(),
        tested: 0,
        outliers: 0,
        outliers_per_frame: Vec::new(),
    };
    for (file, frame) in files.iter().zip(frames.iter_mut()) {
        let dt = read.frame_dt.or(file.pulse_dt_s);
        let (px, basis) = match (read.px_size, dt) {
            (Some(px), Some(dt)) => (px / dt, "calibration"),
            _ => (median::quarter_window_px(frame), "quarter-window"),
        };
        let eps = test.eps_px * px;
        let bad = median::outliers(frame, eps, test.threshold);
        let n = bad.iter().filter(|b| **b).count();
        report.tested += frame.valid.iter().filter(|v| **v).count();
        report.outliers += n;
        report.outliers_per_frame.push(n);
        frame.valid.iter_mut().zip(&bad).for_each(|(v, b)| *v &= !b);
        // Reported for the first frame (the same for every frame with one calibration).
        if report.eps_basis.is_empty() {
            (report.eps_velocity, report.eps_basis) = (eps, basis.to_string());
        }
    }
    Ok(report)
}

/// Comma-separated finite numbers of `flag`.
fn numbers(flag: &str, s: &str) -> anyhow::Result<Vec<f64>> {
    s.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| input(format!("--{flag} '{s}': '{t}' is not a number")))
        })
        .collect()
}

/// The frames `piv compare` compares, each with its name (`FILE`, or `FILE#K` for frame K
/// of a multi-frame file under `--piv-frames`).
fn read_frames(args: &CompareArgs) -> anyhow::Result<Vec<(String, PivField)>> {
    let mut out = Vec::new();
    for path in &args.files {
        let name = path.display().to_string();
        let Some(sel) = &args.piv_frames else {
            out.push((name, args.read.read(path, true)?));
            continue;
        };
        let first = args.read.read_frame(path, Some(0), true)?;
        let n = first.frames_in_file();
        let wanted = frame_selection(sel, n).map_err(|e| input(format!("{name}: {e}")))?;
        let mut first = Some(first);
        for k in wanted {
            let field = match (k, first.take()) {
                (0, Some(f)) => f,
                _ => args.read.read_frame(path, Some(k), true)?,
            };
            out.push((format!("{name}#{k}"), field));
        }
    }
    Ok(out)
}

/// The frames of a file of `n` that `--piv-frames` selects: `all`, `A:B` (inclusive) or
/// `I,J,...`, each below `n`.
fn frame_selection(sel: &str, n: usize) -> Result<Vec<usize>, String> {
    let flag = format!("--piv-frames {sel}");
    let index = |t: &str| -> Result<usize, String> {
        let k: usize = t
            .trim()
            .parse()
            .map_err(|_| format!("{flag}: '{t}' is not a frame index (all, A:B or I,J,...)"))?;
        if k < n {
            Ok(k)
        } else {
            Err(format!(
                "{flag}: frame {k} not in the file (frames 0 to {})",
                n - 1
            ))
        }
    };
    if sel.trim() == "all" {
        return Ok((0..n).collect());
    }
    if let Some((a, b)) = sel.split_once(':') {
        let (a, b) = (index(a)?, index(b)?);
        if a > b {
            return Err(format!("{flag}: the range is empty ({a} > {b})"));
        }
        return Ok((a..=b).collect());
    }
    sel.split(',').map(index).collect()
}

/// Each frame's PIV time: `--piv-time` (one per frame) or the frame's own.
fn frame_times(args: &CompareArgs, files: &[PivField]) -> anyhow::Result<Vec<f64>> {
    if let Some(s) = &args.piv_time {
        let t = numbers("piv-time", s)?;
        if t.len() != files.len() {
            return Err(input(format!(
                "--piv-time: {} times for {} frames (give one per frame)",
                t.len(),
                files.len()
            )));
        }
        return Ok(t);
    }
    files
        .iter()
        .map(|f| {
            f.time_s.ok_or_else(|| {
                input(format!(
                    "{}: the file has no frame time; give --piv-time TAU[,TAU...] (one per frame)",
                    f.source.path
                ))
            })
        })
        .collect()
}

/// The experiment's tail-beat phase zeros (spec 3.5): `--phase-zero`, or the up-crossings
/// of `--tail-track`'s lateral coordinate along the simulation's Z axis.
fn phase_zeros(args: &CompareArgs, map: &Mapping) -> anyhow::Result<Option<Vec<f64>>> {
    let zeros = if let Some(s) = &args.phase_zero {
        let z = numbers("phase-zero", s)?;
        if z.len() < 2 || z.windows(2).any(|w| w[1] <= w[0]) {
            return Err(input(format!(
                "--phase-zero '{s}': need at least two ascending times"
            )));
        }
        z
    } else if let Some(path) = &args.tail_track {
        let z = tail_track_crossings(path, map)?;
        if z.len() < 2 {
            return Err(input(format!(
                "--tail-track {}: the tail completes no whole beat (need two up-crossings, found {})",
                path.display(),
                z.len()
            )));
        }
        z
    } else {
        return Ok(None);
    };
    Ok(Some(zeros))
}

/// Up-crossings of the tail's lateral position in a `tau,x_tail,y_tail` CSV (a header line
/// allowed).
fn tail_track_crossings(path: &Path, map: &Mapping) -> anyhow::Result<Vec<f64>> {
    let flag = format!("--tail-track {}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| input(format!("{flag}: {e}")))?;
    let (_, e_z) = map.axes();
    let (mut t, mut z) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let v: Vec<Option<f64>> = line
            .split(',')
            .map(|c| c.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect();
        match v[..] {
            [Some(tau), Some(x), Some(y)] => {
                if t.last().is_some_and(|&last| tau <= last) {
                    return Err(input(format!("{flag}:{}: tau must increase", i + 1)));
                }
                t.push(tau);
                z.push(x * e_z.x + y * e_z.y);
            }
            _ if t.is_empty() && i == 0 => {} // a header
            _ => {
                return Err(input(format!(
                    "{flag}:{}: expected three numbers tau,x_tail,y_tail",
                    i + 1
                )));
            }
        }
    }
    Ok(up_crossings(&t, &z))
}

fn compare_command(args: CompareArgs) -> anyhow::Result<String> {
    let args = merged(args)?;
    if args.files.is_empty() {
        return Err(input("piv compare: give at least one PIV file"));
    }
    let map = args.map.mapping()?;
    let settings = settings_of(&args)?;
    let (names, files_read): (Vec<String>, Vec<PivField>) = read_frames(&args)?.into_iter().unzip();
    compare::check_frames(&files_read).map_err(input)?;
    let mut frames: Vec<VectorField> = files_read.iter().map(VectorField::from).collect();
    let median = args
        .median_test
        .as_deref()
        .map(|s| median_test(s, &args.read, &files_read, &mut frames))
        .transpose()?;
    let zeros = phase_zeros(&args, &map)?;
    if args.phase_bins.is_some() && zeros.is_none() {
        return Err(input("--phase-bins needs --phase-zero or --tail-track"));
    }
    let times = match (&zeros, &args.t0) {
        (None, None) if args.piv_time.is_none() => None,
        (None, None) => return Err(input("--piv-time needs --t0, --phase-zero or --tail-track")),
        _ => Some(frame_times(&args, &files_read)?),
    };
    let phases = match (&zeros, &times) {
        (Some(z), Some(t)) => Some(
            t.iter()
                .zip(&names)
                .map(|(&tau, f)| {
                    phase_at(z, tau).ok_or_else(|| {
                        input(format!(
                            "{f}: PIV time {tau} is outside the phase zeros {}..{}",
                            z[0],
                            z[z.len() - 1]
                        ))
                    })
                })
                .collect::<anyhow::Result<Vec<f64>>>()?,
        ),
        _ => None,
    };
    if !args.recording.exists() {
        return Err(input(format!("no such file: {}", args.recording.display())));
    }
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args
            .recording
            .file_stem()
            .map_or("compare".into(), |s| s.to_string_lossy());
        args.recording.with_file_name(format!("{stem}-piv"))
    });
    for f in args.files.iter().chain([&args.recording]) {
        if same_path(f, &out) {
            return Err(input(format!("--out {}: is an input", out.display())));
        }
        if args.rrd.as_ref().is_some_and(|r| same_path(f, r)) {
            return Err(input(format!("--rrd {}: is an input", f.display())));
        }
    }
    // A damaged recording is exit 1 with the reader's own words, as for every command.
    if let (Some(bins), Some(phases)) = (args.phase_bins, &phases) {
        let rec = Recording::open(&args.recording)?;
        let zeros = zeros.expect("phases come from zeros");
        let times = times.expect("phases come from times");
        return compare_bins(
            &args, &rec, &frames, &map, &settings, bins, phases, &times, &zeros, median, names,
            &out,
        );
    }
    let measured = compare::average(&frames).map_err(input)?;
    let (selector, wanted) = match (args.step, args.time, args.phase, &phases, &args.t0) {
        (Some(n), ..) => (StepSelector::Step(n), None),
        (_, Some(t), ..) => (StepSelector::Time(t), Some(t)),
        (_, _, Some(p), ..) => (
            StepSelector::Phase {
                phase: p.to_radians(),
                cycle: args.cycle,
            },
            None,
        ),
        // The first frame's phase, matched to the model's (several frames without
        // --phase-bins are averaged as one phase).
        (.., Some(phases), _) => (
            StepSelector::Phase {
                phase: phases[0],
                cycle: args.cycle,
            },
            None,
        ),
        (.., Some(t0)) => {
            let [tau0, t_0] = pair("t0", t0)?;
            let tau = times.as_ref().expect("--t0 reads the times")[0];
            let (l, u) = {
                let case = Snapshot::case_of(&Recording::open(&args.recording)?)
                    .map_err(|e| input(format!("{}: {e:#}", args.recording.display())))?;
                (case.body.l, case.speed())
            };
            let t = map.sim_time(tau, tau0, t_0, l, u);
            (StepSelector::Time(t), Some(t))
        }
        _ => (StepSelector::Last, None),
    };
    let snap = Snapshot::open(&args.recording, selector).map_err(|e| {
        if e.is::<ReadError>() {
            e
        } else {
            input(format!("{}: {e:#}", args.recording.display()))
        }
    })?;
    let mut c = compare::compare(
        &snap,
        &measured,
        &map,
        &settings,
        wanted.map_or(0.0, |t| t - snap.t),
        names,
    )
    .map_err(input)?;
    c.median_test = median;
    c.piv_phase_deg = phases.map(|p| p[0].to_degrees());
    let written = super::report::write_all(&c, &args.recording, &out)?;
    log_rerun(&c, &args)?;
    let mut said = format!(
        "{}\nwrote {} files to {}\n",
        super::report::caption(&c),
        written.len(),
        out.display()
    );
    if let Some(m) = &c.median_test {
        said += &format!(
            "median test: {} of {} vectors marked invalid\n",
            m.outliers, m.tested
        );
    }
    if let Some(f) = &c.fit_offset {
        said += &format!(
            "fit offset (diagnostic): dX = {:.4}, dZ = {:.4} (l) gives RI = {:.4} (RI = {:.4} at zero offset)\n",
            f.dx, f.dz, f.ri, f.ri_at_zero
        );
    }
    Ok(said)
}

/// `--phase-bins M` (spec 3.5): the frames binned by their tail-beat phase, each bin's mean
/// compared with the model averaged at the same phases over its last `--model-cycles`
/// complete cycles; one output directory per bin (`bin-B/`), metrics.csv with a row per bin
/// and metrics.json with the bins' summary in `out`.
#[allow(clippy::too_many_arguments)]
fn compare_bins(
    args: &CompareArgs,
    rec: &Recording,
    frames: &[VectorField],
    map: &Mapping,
    settings: &Settings,
    bins: usize,
    phases: &[f64],
    times: &[f64],
    zeros: &[f64],
    median: Option<MedianReport>,
    names: Vec<String>,
    out: &Path,
) -> anyhow::Result<String> {
    if !(1..=360).contains(&bins) {
        return Err(input(format!(
            "--phase-bins {bins}: allowed range is 1..=360"
        )));
    }
    if settings.fit_offset.is_some() {
        return Err(input(
            "--fit-offset: not with --phase-bins (fit one phase at a time)",
        ));
    }
    let n_min = args.n_min.unwrap_or(N_MIN);
    if n_min == 0 {
        return Err(input("--n-min 0: allowed range is >= 1"));
    }
    let cycles = args.model_cycles.unwrap_or(1);
    if cycles == 0 {
        return Err(input("--model-cycles 0: allowed range is >= 1"));
    }
    let phased: Vec<(f64, &VectorField)> = phases.iter().copied().zip(frames).collect();
    let binned = phase_average(&phased, bins, n_min).map_err(input)?;
    // The model at every frame's phase in each of its last `cycles` cycles, read at once.
    let selectors: Vec<StepSelector> = phases
        .iter()
        .flat_map(|&phase| (0..cycles).map(move |back| StepSelector::RecentPhase { phase, back }))
        .collect();
    let snaps = Snapshot::from_recording_many(rec, &selectors)
        .map_err(|e| input(format!("{}: {e:#}", args.recording.display())))?;
    std::fs::create_dir_all(out).map_err(|e| input(format!("--out {}: {e}", out.display())))?;
    let mut rows = Vec::new();
    for (b, bin) in binned.iter().enumerate() {
        let members: Vec<usize> = (0..phases.len())
            .filter(|&i| bin_of(phases[i], bins) == b)
            .collect();
        if members.is_empty() {
            continue;
        }
        let bin_snaps: Vec<&Snapshot> = members
            .iter()
            .flat_map(|&i| &snaps[i * cycles..(i + 1) * cycles])
            .collect();
        let samples = bin_snaps
            .iter()
            .map(|s| ModelOnGrid::sample(s, &bin.mean.grid, map, settings, crate::Vec2::zeros()))
            .collect::<anyhow::Result<Vec<_>>>()
            .map_err(input)?;
        let model = ModelOnGrid::mean(&samples).expect("a bin with frames has samples");
        let files: Vec<String> = members.iter().map(|&i| names[i].clone()).collect();
        let mut c =
            compare::compare_with(bin_snaps[0], &bin.mean, &model, map, settings, 0.0, files)
                .map_err(input)?;
        c.median_test = median.clone();
        let dir = out.join(format!("bin-{b}"));
        super::report::write_all(&c, &args.recording, &dir)?;
        rows.push(BinRow {
            bin: b,
            phase_lo_deg: 360.0 * b as f64 / bins as f64,
            phase_hi_deg: 360.0 * (b + 1) as f64 / bins as f64,
            frames: members,
            model_steps: bin_snaps.iter().map(|s| s.step).collect(),
            nodes_valid: bin.mean.valid.iter().filter(|v| **v).count(),
            variability: variability(bin).unwrap_or(0.0),
            variability_defined: variability(bin).is_some(),
            metrics: c.metrics.clone(),
            omega_nrmse: c.omega_nrmse,
            vortices_measured: c.vortices_measured.len(),
            vortices_simulated: c.vortices_simulated.len(),
            matched: c.matching.pairs.len(),
            dir: dir.display().to_string(),
        });
    }
    let file = PhaseBinsFile {
        recording: args.recording.display().to_string(),
        files: names,
        frame_time: times.to_vec(),
        frame_phase_deg: phases.iter().map(|p| p.to_degrees()).collect(),
        phase_zeros: zeros.to_vec(),
        bins,
        n_min,
        model_cycles: cycles,
        mapping: *map,
        settings: settings.clone(),
        median_test: median,
        rows,
    };
    super::report::write_bins(&file, out)?;
    let mut said = String::new();
    for r in &file.rows {
        said += &format!(
            "bin {} [{:.0}, {:.0}) deg, {} frames: RI = {:.3}, NRMSE = {:.3}, variability = {:.3}\n",
            r.bin,
            r.phase_lo_deg,
            r.phase_hi_deg,
            r.frames.len(),
            r.metrics.ri,
            r.metrics.nrmse,
            r.variability
        );
    }
    said += &format!("wrote {} bins to {}\n", file.rows.len(), out.display());
    Ok(said)
}

/// `undulate field --like PIVFILE`: the model at step `snap` sampled on the PIV file's grid
/// as the PIV measures (window-averaged, the mapping of `piv compare`), given in the PIV's
/// coordinates and units: x, y in m (y up, the axes `--at` is given in), u, v in m/s as the
/// PIV sees them (a flume's stream included), omega counter-clockwise in 1/s. Nodes within
/// `body_margin` (body lengths) of the body are invalid. `window` is the interrogation
/// window in m [default: twice the grid spacing]. With the field, the body outline in the
/// same coordinates.
pub fn field_like(
    snap: &Snapshot,
    like: &Path,
    read: &ReadArgs,
    map: &MapArgs,
    window: Option<f64>,
    body_margin: f64,
) -> anyhow::Result<(Field, Vec<crate::Vec2>)> {
    let map = map.mapping()?;
    let piv = VectorField::from(&read.read(like, true)?);
    let settings = Settings {
        window: window.map(|w| positive("window", Some(w))).transpose()?,
        body_margin,
        ..Settings::default()
    };
    let model = ModelOnGrid::sample(snap, &piv.grid, &map, &settings, crate::Vec2::zeros())
        .map_err(input)?;
    let speed = snap.case.speed();
    let q: Vec<crate::Vec2> = model
        .q
        .iter()
        .map(|&q| map.velocity_to_piv(q, speed, true))
        .collect();
    // Vorticity scales by (U_p / L) (l / U); the comparison frame already has the PIV's
    // handedness.
    let to_piv = map.speed / map.length * snap.case.body.l / speed;
    let omega = model.window_vorticity();
    let keep = |v: f64, k: usize| if model.mask[k] { v + 0.0 } else { 0.0 };
    let scale = map.length / snap.case.body.l;
    let at = crate::Vec2::new(map.at[0], map.at[1]);
    let body = model.body.iter().map(|&p| at + scale * p).collect();
    let field = Field {
        step: snap.step,
        t: snap.t,
        frame: "piv".into(),
        sampling: "window".into(),
        core_radius: 0.0,
        window_x: model.window[0] * scale,
        window_z: model.window[1] * scale,
        nx: piv.grid.nx() as u64,
        nz: piv.grid.ny() as u64,
        x: piv.grid.x.clone(),
        z: piv.grid.y.clone(),
        u: q.iter().enumerate().map(|(k, q)| keep(q.x, k)).collect(),
        w: q.iter().enumerate().map(|(k, q)| keep(q.y, k)).collect(),
        omega: omega
            .iter()
            .enumerate()
            .map(|(k, w)| keep(w * to_piv, k))
            .collect(),
        valid: model.mask.iter().map(|&v| u8::from(v)).collect(),
    };
    Ok((field, body))
}

/// The comparison to Rerun, if asked for.
#[cfg(feature = "rerun")]
fn log_rerun(c: &compare::Comparison, args: &CompareArgs) -> anyhow::Result<()> {
    use crate::record::rerun_sink::Target;
    let name = args
        .recording
        .file_stem()
        .map_or("compare".into(), |s| s.to_string_lossy());
    if let Some(path) = &args.rrd {
        super::rerun_out::log(c, &Target::Save(path.clone()), &name)?;
    }
    if args.rerun
        && let Err(e) = super::rerun_out::log(c, &Target::Spawn, &name)
    {
        eprintln!("warning: {e:#}; the comparison is written without the viewer");
    }
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn log_rerun(_: &compare::Comparison, args: &CompareArgs) -> anyhow::Result<()> {
    if args.rrd.is_some() || args.rerun {
        return Err(input(
            "this build has no Rerun support (built without the `rerun` feature)",
        ));
    }
    Ok(())
}
