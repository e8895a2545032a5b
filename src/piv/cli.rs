//! The `undulate piv` commands: inspect, convert and compare (spec piv.md 6). Every input a
//! user types is checked; a bad one is one line naming the file, line or flag ([`InputError`],
//! exit code 2).

use super::compare::{self, Settings};
use super::map::{Direction, Flow, Mapping, Origin};
use super::write::Writer;
use super::{Format, PivField, ReadOptions, read};
use crate::field::{FrameKind, Snapshot, StepSelector};
use crate::record::reader::Recording;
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
    /// Frame (zone) index in multi-frame files, 0 the first.
    #[arg(long)]
    pub frame: Option<usize>,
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
            frame: self.frame,
            ..ReadOptions::default()
        })
    }

    /// Reads `path` and converts it to SI when asked to (or when it is already in m).
    fn read(&self, path: &Path, si: bool) -> anyhow::Result<PivField> {
        let opts = self.options()?;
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

/// `piv compare`: flags, or the same keys in `--config compare.toml` (flags win).
#[derive(clap::Args, Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct CompareArgs {
    /// The recording (MCAP) to compare.
    #[serde(skip)]
    pub recording: PathBuf,
    /// PIV files, averaged node by node when several (one phase).
    pub files: Vec<PathBuf>,
    /// TOML file with the keys of the flags below (sections [piv], [map], [time], [metrics]
    /// allowed).
    #[arg(long)]
    #[serde(skip)]
    pub config: Option<PathBuf>,
    #[command(flatten)]
    #[serde(skip)]
    pub read: ReadArgs,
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
    /// PIV time of the frame (s), mapped to simulated time through --t0 [default: the
    /// file's own frame time, when it has one and --t0 is given].
    #[arg(long, requires = "t0", allow_negative_numbers = true)]
    pub piv_time: Option<f64>,
    /// TAU0,T0: PIV time TAU0 (s) is simulated time T0; later PIV times scale by
    /// (U_p / L) (l / U).
    #[arg(long, allow_hyphen_values = true, value_name = "TAU0,T0")]
    pub t0: Option<String>,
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
    "frame",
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
    let (mut read_keys, mut rest) = (toml::Table::new(), toml::Table::new());
    for (k, v) in table {
        let items = match v {
            toml::Value::Table(t) if ["piv", "map", "time", "metrics"].contains(&k.as_str()) => t,
            v => toml::Table::from_iter([(k, v)]),
        };
        for (k, v) in items {
            if READ_KEYS.contains(&k.as_str()) {
                read_keys.insert(k, v);
            } else {
                rest.insert(k, v);
            }
        }
    }
    let file: CompareArgs = toml::Value::Table(rest).try_into().map_err(|e| bad(&e))?;
    let read: ReadArgs = toml::Value::Table(read_keys)
        .try_into()
        .map_err(|e| bad(&e))?;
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
    r.frame = r.frame.or(read.frame);
    macro_rules! or {
        ($($f:ident),*) => { $( args.$f = args.$f.take().or(file.$f); )* };
    }
    or!(
        length,
        speed,
        flow,
        direction,
        origin,
        at,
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
        out
    );
    args.mirror |= file.mirror;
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

fn compare_command(args: CompareArgs) -> anyhow::Result<String> {
    let args = merged(args)?;
    if args.files.is_empty() {
        return Err(input("piv compare: give at least one PIV file"));
    }
    let map = Mapping {
        length: positive("length", args.length)?,
        speed: positive("speed", args.speed)?,
        direction: args.direction.as_deref().unwrap_or("-x").parse::<Direction>().map_err(|e| input(format!("--direction {e}")))?,
        mirror: args.mirror,
        origin: args.origin.unwrap_or(Origin::Nose),
        at: pair("at", args.at.as_deref().ok_or_else(|| input("--at X,Y is required: where the --origin point of the body is in the PIV image (m)"))?)?,
        flow: args.flow.ok_or_else(|| input("--flow is required: flume or still"))?,
    };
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
    };
    if !(0.0..=1.0).contains(&settings.gamma1_min) {
        return Err(input("--gamma1-min: allowed range is [0, 1]"));
    }
    let fields = args
        .files
        .iter()
        .map(|f| args.read.read(f, true))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let measured = compare::average(&fields).map_err(input)?;
    if !args.recording.exists() {
        return Err(input(format!("no such file: {}", args.recording.display())));
    }
    // A damaged recording is exit 1 with the reader's own words, as for every command.
    let rec = Recording::open(&args.recording)?;
    let (selector, wanted) = match (args.step, args.time, args.phase) {
        (Some(n), ..) => (StepSelector::Step(n), None),
        (_, Some(t), _) => (StepSelector::Time(t), Some(t)),
        (.., Some(p)) => (
            StepSelector::Phase {
                phase: p.to_radians(),
                cycle: args.cycle,
            },
            None,
        ),
        _ => (StepSelector::Last, None),
    };
    let snap = Snapshot::from_recording(&rec, selector)
        .map_err(|e| input(format!("{}: {e:#}", args.recording.display())))?;
    let files: Vec<String> = args.files.iter().map(|f| f.display().to_string()).collect();
    let c = compare::compare(
        &snap,
        &measured,
        &map,
        &settings,
        wanted.map_or(0.0, |t| t - snap.t),
        files,
    )
    .map_err(input)?;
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
    }
    for f in args.files.iter().chain([&args.recording]) {
        if args.rrd.as_ref().is_some_and(|r| same_path(f, r)) {
            return Err(input(format!("--rrd {}: is an input", f.display())));
        }
    }
    let written = super::report::write_all(&c, &args.recording, &out)?;
    log_rerun(&c, &args)?;
    Ok(format!(
        "{}\nwrote {} files to {}\n",
        super::report::caption(&c),
        written.len(),
        out.display()
    ))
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
