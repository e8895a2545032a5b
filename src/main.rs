//! `undulate`: the command line. Parses, loads the case, runs, reports.

use anyhow::Context;
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use undulate::case::{BUILTIN, Case, CaseError};
use undulate::field::output::Field;
use undulate::field::{FrameKind, GridSpec, Sampling, Snapshot, StepSelector};
use undulate::piv::cli::{InputError, PivCommand};
use undulate::record::export::{ExportError, Format as ExportFormat, Selection};
use undulate::record::mcap_sink::{McapSink, WriteFailed};
use undulate::record::reader::{ReadError, Recording};
use undulate::record::topics::Encoding;
use undulate::record::{Sink, topics};
use undulate::sim::{Checkpoint, Checkpoints, RunOutcome, Simulation};
use undulate::summary::{StepFigures, summarise};
use undulate::sweep::SweepError;
use undulate::sweep::cli::SweepArgs;

/// println! that ends the program quietly when stdout is a closed pipe (`undulate bench | head`)
/// instead of panicking; everything printed this way comes after the recording is closed.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($arg)*).is_err() {
            std::process::exit(0);
        }
    }};
}

#[derive(Parser)]
#[command(
    version,
    about = "Unsteady vortex panel methods for undulatory swimming"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in cases.
    Cases,
    /// Run a case (built-in name or TOML file) and record it to MCAP.
    Run {
        /// Built-in case name or path to a case TOML file.
        case: String,
        /// Output MCAP file [default: recordings/<case>.mcap].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a case parameter, e.g. --set body.N=80 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Do not write the MCAP recording.
        #[arg(long)]
        no_mcap: bool,
        /// Keep the whole state every N steps in <out>.checkpoint (for `undulate resume`).
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Serve the run live to Foxglove (its WebSocket protocol) at ADDR, host:port; port 0
        /// picks a free one [default: 127.0.0.1:8765].
        #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
        foxglove: Option<std::net::SocketAddr>,
        /// Encoding of the data topics' messages in the MCAP recording.
        #[arg(long, value_enum, default_value_t)]
        encoding: Encoding,
        #[command(flatten)]
        rerun: RerunArgs,
    },
    /// Continue a run from its checkpoint into a new recording (bit-identical to the run
    /// that was not interrupted, from the checkpoint's step on).
    Resume {
        checkpoint: PathBuf,
        /// Output MCAP file [default: <checkpoint>.from-<step>.mcap beside it].
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        no_mcap: bool,
        /// Keep checkpoints every N steps (in <out>.checkpoint).
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Serve the run live to Foxglove (its WebSocket protocol) at ADDR, host:port; port 0
        /// picks a free one [default: 127.0.0.1:8765].
        #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
        foxglove: Option<std::net::SocketAddr>,
        /// Encoding of the data topics' messages in the MCAP recording [default: the
        /// checkpointed run's].
        #[arg(long, value_enum)]
        encoding: Option<Encoding>,
        #[command(flatten)]
        rerun: RerunArgs,
    },
    /// Turn an MCAP recording into a Rerun stream (viewer or .rrd), as if it ran live.
    Replay {
        file: PathBuf,
        #[command(flatten)]
        rerun: RerunArgs,
    },
    /// Summarise a recording: topics, message counts, time range, case, fields.
    Inspect { file: PathBuf },
    /// Write everything readable in a damaged recording (an interrupted run's, a truncated
    /// copy) to a new, valid and indexed recording.
    Recover {
        file: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Write topics as CSV or Parquet: scalar fields one row per step; with array fields the
    /// long format, one row per element (step, t, index, fields).
    Export {
        file: PathBuf,
        /// A topic, or a topic and its fields: /loads or /loads:t,cl,dp (repeatable).
        #[arg(
            long = "topic",
            value_name = "TOPIC[:FIELDS]",
            default_value = "/loads"
        )]
        topics: Vec<String>,
        /// Comma-separated field names of the one topic [default: every scalar field].
        #[arg(long, value_delimiter = ',')]
        fields: Vec<String>,
        /// Output file for one topic; a directory (one TOPIC.csv or TOPIC.parquet each) for
        /// several [default: standard output, one topic, CSV only].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Table format: CSV, or Parquet (typed columns: floats DOUBLE, step and index INT64).
        #[arg(long, value_enum, default_value_t)]
        format: ExportFormat,
    },
    /// Regenerate the JSON Schemas and .proto files of the message types.
    Schemas {
        #[arg(long, default_value = "schemas")]
        out: PathBuf,
    },
    /// Sample the simulated flow field of a recording on a grid, as CSV or an MCAP /field.
    Field {
        recording: PathBuf,
        #[command(flatten)]
        when: WhenArgs,
        /// Grid in the chosen frame: x0:x1:dx,z0:z1:dz (body lengths).
        #[arg(
            long,
            allow_hyphen_values = true,
            required_unless_present = "like",
            conflicts_with = "like"
        )]
        grid: Option<GridSpec>,
        /// Sample on this PIV file's grid instead, placed by the mapping flags of `piv
        /// compare` (--length --speed --flow --direction --mirror --origin --at, reading flags
        /// such as --y-down --px-size), and write the field in the PIV's coordinates and
        /// units: x, y in m (y up), u, v in m/s as the PIV measures them, omega in 1/s.
        #[arg(long, value_name = "PIVFILE")]
        like: Option<PathBuf>,
        #[command(flatten)]
        like_read: Box<undulate::piv::cli::ReadArgs>,
        #[command(flatten)]
        like_map: Box<undulate::piv::cli::MapArgs>,
        /// Frame of positions and velocities.
        #[arg(long, value_enum, default_value = "lab")]
        frame: FrameKind,
        /// Average over a PIV interrogation window of full width W (or WX,WZ) [default: twice
        /// the grid spacing, 50 % overlap]; with --like, W in m.
        #[arg(long, value_name = "W[,WZ]", conflicts_with = "eval_core")]
        window: Option<String>,
        /// Sample at the nodes instead: `solver` (the solver's kernel) or `lamb-oseen:R` (a
        /// display core of radius R).
        #[arg(long, value_name = "CORE")]
        eval_core: Option<Sampling>,
        /// Nodes closer than this to the body are invalid (body lengths).
        #[arg(long, default_value_t = 0.02)]
        body_margin: f64,
        /// Output: .csv or .mcap [default: CSV on standard output, unless the field goes to
        /// Rerun].
        #[arg(long)]
        out: Option<PathBuf>,
        /// The field as Rerun entities under field/ (arrows, vorticity image, body), on the
        /// run's step and sim_time timelines.
        #[command(flatten)]
        rerun: RerunArgs,
    },
    /// PIV files: inspect, convert, and compare with a recording's flow field.
    #[command(subcommand)]
    Piv(PivCommand),
    /// Parameter sweeps: run them here (--jobs N) or on Slurm (--slurm), follow, collect.
    Sweep(SweepArgs),
    /// Run the validation anchors and print reference, computed and error.
    Validate {
        /// Print the anchor table as JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Also draw every anchor against its reference into DIR (anchors.png, anchors.svg).
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        /// Figure files for --plots.
        #[arg(long, value_enum, default_value = "both")]
        format: undulate::plot::Format,
        /// Only these anchor groups (comma-separated, e.g. Theodorsen,Wagner) [default: all].
        #[arg(long, value_delimiter = ',')]
        group: Vec<String>,
    },
    /// Draw the figures of a recording (.mcap): force coefficients, wake, dp(s, t), and M(s, t),
    /// skin friction and recoil when the recording has them; or a summary figure of a sweep's
    /// table (results.csv or its directory) against one or two swept parameters (--x, --y).
    Plot {
        input: PathBuf,
        /// A recording's figures: their directory (created if missing) [default: plots]. A
        /// sweep table's: the figure file, .png or .svg.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Step of the wake figure [default: the last step with /wake].
        #[arg(long)]
        step: Option<u64>,
        /// Figure files of a recording.
        #[arg(long, value_enum, default_value = "both")]
        format: undulate::plot::Format,
        /// Sweep table: the swept parameter on the horizontal axis.
        #[arg(long)]
        x: Option<String>,
        /// Sweep table: a second swept parameter, one line per value.
        #[arg(long)]
        x2: Option<String>,
        /// Sweep table: the summary figure (a column of the table).
        #[arg(long)]
        y: Option<String>,
    },
    /// Time a case: per-step cost with and without recoil, and of the MCAP and Rerun sinks.
    Bench {
        case: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// Which recorded step: at most one of --step, --time, --phase [default: the last step with
/// /body, /loads and /wake].
#[derive(clap::Args)]
struct WhenArgs {
    /// Step number (1 for the first).
    #[arg(long, conflicts_with_all = ["time", "phase"])]
    step: Option<u64>,
    /// The step nearest to this time (l/U units).
    #[arg(long, conflicts_with = "phase")]
    time: Option<f64>,
    /// Tail-beat phase in degrees [0, 360), 0 at the tail's up-crossing of its mean.
    #[arg(long, value_name = "DEG")]
    phase: Option<f64>,
    /// Complete tail-beat cycle for --phase (0 the first) [default: the last].
    #[arg(long, requires = "phase")]
    cycle: Option<usize>,
}

impl WhenArgs {
    fn selector(&self) -> StepSelector {
        match (self.step, self.time, self.phase) {
            (Some(n), ..) => StepSelector::Step(n),
            (_, Some(t), _) => StepSelector::Time(t),
            (.., Some(p)) => StepSelector::Phase {
                phase: p.to_radians(),
                cycle: self.cycle,
            },
            _ => StepSelector::Last,
        }
    }
}

/// Where to send a Rerun stream (any combination).
#[derive(clap::Args, Default)]
struct RerunArgs {
    /// Stream to a Rerun viewer, spawning one if none is running.
    #[arg(long)]
    rerun: bool,
    /// Stream to the Rerun viewer or server at this gRPC URL.
    #[arg(long, value_name = "URL")]
    rerun_connect: Option<String>,
    /// Save the Rerun stream to a .rrd file.
    #[arg(long, value_name = "PATH")]
    rrd: Option<PathBuf>,
}

impl RerunArgs {
    /// A build without the `rerun` feature refuses every Rerun flag (exit 2).
    fn supported(&self) -> Result<(), UsageError> {
        if cfg!(not(feature = "rerun"))
            && (self.rerun || self.rerun_connect.is_some() || self.rrd.is_some())
        {
            return Err(UsageError(
                "this build has no Rerun support (built without the `rerun` feature)".into(),
            ));
        }
        Ok(())
    }

    /// The viewers asked for: a spawned one, one at a gRPC URL.
    #[cfg(feature = "rerun")]
    fn live(&self) -> impl Iterator<Item = undulate::record::rerun_sink::Target> + '_ {
        use undulate::record::rerun_sink::Target;
        self.rerun
            .then_some(Target::Spawn)
            .into_iter()
            .chain(self.rerun_connect.clone().map(Target::Connect))
    }

    /// The Rerun sinks asked for, with the views of `case` (every view without one). A viewer
    /// that cannot be reached is a warning: the run goes on without it. A .rrd that cannot be
    /// created is an error.
    fn sinks(&self, case_name: &str, case: Option<&Case>) -> anyhow::Result<Vec<Box<dyn Sink>>> {
        self.supported()?;
        #[cfg(feature = "rerun")]
        {
            use undulate::record::rerun_sink::{RerunSink, Target, Views};
            let views = case.map_or(
                Views {
                    recoil: true,
                    drag: true,
                    beam: true,
                    lattice: true,
                },
                Views::of_case,
            );
            let mut out: Vec<Box<dyn Sink>> = Vec::new();
            use std::time::Duration;
            use undulate::record::detached::{Detached, WhenFull};
            // A viewer may fall behind and lose steps, never hold the run; a file gets every
            // step. Both run on threads of their own.
            for target in self.live() {
                match RerunSink::new(&target, case_name, views) {
                    Ok(s) => out.push(Box::new(Detached::new(
                        "the Rerun viewer",
                        Box::new(s),
                        WhenFull::Drop,
                        Duration::from_secs(8),
                    )?)),
                    Err(e) => eprintln!("warning: {e:#}; running without the viewer"),
                }
            }
            if let Some(path) = &self.rrd {
                let file = RerunSink::new(&Target::Save(path.clone()), case_name, views)?;
                out.push(Box::new(Detached::new(
                    &format!("the Rerun file {}", path.display()),
                    Box::new(file),
                    WhenFull::Wait,
                    Duration::from_secs(120),
                )?));
            }
            Ok(out)
        }
        #[cfg(not(feature = "rerun"))]
        {
            let _ = (case_name, case);
            Ok(Vec::new())
        }
    }

    /// Sends a sampled field and the body outline to the Rerun targets asked for (spec
    /// piv.md 6, `field --rrd`), as `sinks` treats them: an unreachable viewer is a warning,
    /// a .rrd that cannot be written an error.
    fn log_field(&self, field: &Field, body: &[undulate::Vec2], name: &str) -> anyhow::Result<()> {
        self.supported()?;
        #[cfg(feature = "rerun")]
        {
            use undulate::field::rerun_out::log;
            use undulate::record::rerun_sink::Target;
            for target in self.live() {
                if let Err(e) = log(field, body, &target, name) {
                    eprintln!("warning: {e:#}; the field is not shown");
                }
            }
            if let Some(path) = &self.rrd {
                log(field, body, &Target::Save(path.clone()), name)?;
            }
        }
        #[cfg(not(feature = "rerun"))]
        let _ = (field, body, name);
        Ok(())
    }
}

/// Failures the user can fix (bad case, bad arguments): exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct UsageError(String);

impl From<CaseError> for UsageError {
    fn from(e: CaseError) -> Self {
        UsageError(e.0)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<UsageError>().is_some()
                || e.downcast_ref::<InputError>().is_some()
                || e.downcast_ref::<SweepError>().is_some()
            {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

fn dispatch(command: Command) -> anyhow::Result<ExitCode> {
    match command {
        Command::Cases => {
            for (name, _) in BUILTIN {
                let case = Case::load(name, &[]).map_err(UsageError::from)?;
                say!("{name:<14} {}", case.description);
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Run {
            case: case_arg,
            out,
            set,
            no_mcap,
            checkpoint_every,
            foxglove,
            encoding,
            rerun,
        } => {
            let case = Case::load(&case_arg, &set).map_err(UsageError::from)?;
            for w in case.warnings() {
                eprintln!("warning: {w}");
            }
            let sim = Simulation::new(&case).map_err(UsageError::from)?;
            let out = out
                .unwrap_or_else(|| PathBuf::from("recordings").join(format!("{}.mcap", case.name)));
            let opts = Output {
                out,
                no_mcap,
                checkpoint_every,
                foxglove,
                encoding,
                inputs: Path::new(&case_arg)
                    .is_file()
                    .then(|| PathBuf::from(&case_arg))
                    .into_iter()
                    .collect(),
            };
            run(sim, &opts, &rerun)
        }
        Command::Resume {
            checkpoint,
            out,
            no_mcap,
            checkpoint_every,
            foxglove,
            encoding,
            rerun,
        } => {
            let text = std::fs::read(&checkpoint).map_err(|e| {
                UsageError(format!(
                    "cannot read checkpoint {}: {e}",
                    checkpoint.display()
                ))
            })?;
            let cp: Checkpoint = serde_json::from_slice(&text).map_err(|e| {
                UsageError(format!("{} is not a checkpoint: {e}", checkpoint.display()))
            })?;
            let sim = Simulation::resume(&cp).map_err(|e| UsageError(format!("{e:#}")))?;
            let out =
                out.unwrap_or_else(|| checkpoint.with_extension(format!("from-{}.mcap", cp.step)));
            let opts = Output {
                out,
                no_mcap,
                checkpoint_every,
                foxglove,
                encoding: encoding.or(cp.encoding).unwrap_or_default(),
                inputs: vec![checkpoint],
            };
            run(sim, &opts, &rerun)
        }
        Command::Replay { file, rerun } => {
            if let Some(rrd) = &rerun.rrd {
                not_an_input("--rrd", rrd, std::slice::from_ref(&file))?;
            }
            let rec = open_recording(&file)?;
            if !(rerun.rerun || rerun.rerun_connect.is_some() || rerun.rrd.is_some()) {
                return Err(
                    UsageError("replay: give --rerun, --rerun-connect or --rrd".into()).into(),
                );
            }
            let name = file
                .file_stem()
                .map_or("replay".into(), |s| s.to_string_lossy());
            // The .rrd is written beside its path and renamed when whole: a failed replay
            // leaves nothing behind.
            let partial = rerun.rrd.as_ref().map(|p| p.with_extension("rrd.partial"));
            let steps = RerunArgs {
                rrd: partial.clone(),
                rerun_connect: rerun.rerun_connect.clone(),
                ..rerun
            }
            .sinks(&name, recorded_case(&rec).as_ref())
            .and_then(|mut sinks| undulate::record::replay::replay(&rec, &mut sinks));
            if let (Some(partial), Some(rrd)) = (&partial, &rerun.rrd) {
                match &steps {
                    Ok(_) => std::fs::rename(partial, rrd).with_context(|| {
                        format!("renaming {} to {}", partial.display(), rrd.display())
                    })?,
                    Err(_) => {
                        let _ = std::fs::remove_file(partial);
                    }
                }
            }
            let steps = steps?;
            say!("replayed {steps} steps from {}", file.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Inspect { file } => inspect(&open_recording(&file)?),
        Command::Recover { file, out } => recover(&file, &out),
        Command::Export {
            file,
            topics,
            fields,
            out,
            format,
        } => {
            let mut topics = topics
                .iter()
                .map(|t| t.parse::<Selection>().map_err(UsageError))
                .collect::<Result<Vec<_>, _>>()?;
            if !fields.is_empty() {
                let [one] = topics.as_mut_slice() else {
                    return Err(UsageError(
                        "--fields: with several topics give the fields as --topic TOPIC:FIELDS"
                            .into(),
                    )
                    .into());
                };
                one.fields.extend(fields);
            }
            if let Some(out) = &out {
                not_an_input("--out", out, std::slice::from_ref(&file))?;
            }
            let rec = open_recording(&file)?;
            match undulate::record::export::export(&rec, &topics, out.as_deref(), format) {
                Err(e) if is_broken_pipe(&e) => Ok(ExitCode::SUCCESS),
                Err(e) if e.downcast_ref::<ExportError>().is_some() => {
                    Err(UsageError(format!("{e:#}")).into())
                }
                Err(e) => Err(e),
                Ok(_) => Ok(ExitCode::SUCCESS),
            }
        }
        Command::Schemas { out } => {
            for path in topics::write_all(&out)? {
                say!("wrote {path}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Field {
            recording,
            when,
            grid,
            like,
            like_read,
            like_map,
            frame,
            window,
            eval_core,
            body_margin,
            out,
            rerun,
        } => {
            rerun.supported()?;
            let mut inputs = vec![recording.clone()];
            inputs.extend(like.clone());
            for (flag, path) in [("--out", &out), ("--rrd", &rerun.rrd)] {
                if let Some(path) = path {
                    not_an_input(flag, path, &inputs)?;
                }
            }
            if like.is_some() && (frame != FrameKind::Lab || eval_core.is_some()) {
                return Err(UsageError(
                    "--like: the field is given as the PIV measures it (window-averaged, PIV axes); --frame and --eval-core do not apply".into(),
                )
                .into());
            }
            let like_window = match (&like, &window) {
                (Some(_), Some(w)) => Some(w.parse::<f64>().map_err(|_| {
                    UsageError(format!("--window {w}: with --like, one width in m"))
                })?),
                _ => None,
            };
            must_exist(&recording)?;
            // The reader's own errors (a damaged file) are exit 1, as for every command.
            let snap = Snapshot::open(&recording, when.selector())
                .and_then(|s| s.check_frame(frame).map(|()| s))
                .map_err(|e| {
                    if e.is::<ReadError>() {
                        e
                    } else {
                        UsageError(format!("{}: {e:#}", recording.display())).into()
                    }
                })?;
            let (field, body) = match (&like, grid) {
                (Some(piv), _) => undulate::piv::cli::field_like(
                    &snap,
                    piv,
                    &like_read,
                    &like_map,
                    like_window,
                    body_margin,
                )?,
                (None, Some(grid)) => {
                    let sampling = match (window, eval_core) {
                        (Some(w), _) => format!("window:{w}")
                            .parse()
                            .map_err(|e| UsageError(format!("--window: {e}")))?,
                        (None, Some(core)) => core,
                        (None, None) => Sampling::Window {
                            wx: 2.0 * (grid.x[1] - grid.x[0]),
                            wz: 2.0 * (grid.z[1] - grid.z[0]),
                        },
                    };
                    (
                        Field::sample(&snap, &grid.x, &grid.z, frame, sampling, body_margin),
                        snap.body_outline(frame),
                    )
                }
                (None, None) => unreachable!("clap requires --grid or --like"),
            };
            let to_rerun = rerun.rerun || rerun.rerun_connect.is_some() || rerun.rrd.is_some();
            if to_rerun {
                let name = recording
                    .file_stem()
                    .map_or("field".into(), |s| s.to_string_lossy());
                rerun.log_field(&field, &body, &name)?;
                if let Some(path) = &rerun.rrd {
                    say!(
                        "wrote {} (step {}, t = {})",
                        path.display(),
                        field.step,
                        field.t
                    );
                }
            }
            match out {
                Some(path) if path.extension().is_some_and(|e| e == "mcap") => {
                    field.write_mcap(&path, &recording.display().to_string())?;
                    say!(
                        "wrote {} (step {}, t = {})",
                        path.display(),
                        field.step,
                        field.t
                    );
                }
                Some(path) => {
                    let mut w = std::io::BufWriter::new(
                        std::fs::File::create(&path)
                            .with_context(|| format!("creating {}", path.display()))?,
                    );
                    field.write_csv(&mut w)?;
                    std::io::Write::flush(&mut w)?;
                    say!(
                        "wrote {} (step {}, t = {})",
                        path.display(),
                        field.step,
                        field.t
                    );
                }
                None if to_rerun => {}
                None => match field.write_csv(&mut std::io::stdout().lock()) {
                    Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                    r => r?,
                },
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Piv(cmd) => {
            let text = undulate::piv::cli::run(cmd)?;
            print_out(&text)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Sweep(args) => undulate::sweep::cli::dispatch(args),
        Command::Validate {
            json,
            plots,
            format,
            group,
        } => validate(json, plots.as_deref(), format, &group),
        Command::Plot {
            input,
            out,
            step,
            format,
            x,
            x2,
            y,
        } => plot(input, out, step, format, x, x2, y),
        Command::Bench { case, set } => bench(&case, &set),
    }
}

/// The case a recording was run with (its `case` metadata record), if it has a readable one.
fn recorded_case(rec: &Recording) -> Option<Case> {
    let meta = rec.metadata().ok()?;
    Case::parse(meta.get("case")?.get("toml")?, &[]).ok()
}

/// Opens a recording for reading. A file that is not a readable recording (empty, not MCAP,
/// foreign, damaged or truncated) is exit code 1, with the same words from every command.
fn open_recording(file: &Path) -> anyhow::Result<Recording> {
    must_exist(file)?;
    Recording::open(file)
}

/// A missing recording is a usage error (exit 2), with a word on a killed run's leftover.
fn must_exist(file: &Path) -> anyhow::Result<()> {
    if !file.exists() {
        return Err(UsageError(format!(
            "no such file: {}{}",
            file.display(),
            partial_hint(file)
        ))
        .into());
    }
    Ok(())
}

/// A run killed before it closed its recording leaves it in `.<name>.<pid>.partial` beside
/// the path: says where, and how to recover it.
fn partial_hint(file: &Path) -> String {
    let (Some(dir), Some(name)) = (file.parent(), file.file_name()) else {
        return String::new();
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    let found = std::fs::read_dir(dir).ok().and_then(|entries| {
        entries
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .find(|n| n.starts_with(&prefix) && n.ends_with(".partial"))
    });
    match found {
        Some(p) => {
            let p = dir.join(p);
            format!(
                " (a run that did not finish left {}: `undulate recover {} --out {}`)",
                p.display(),
                p.display(),
                file.display()
            )
        }
        None => String::new(),
    }
}

/// `undulate recover`: everything readable into a new recording.
fn recover(file: &Path, out: &Path) -> anyhow::Result<ExitCode> {
    not_an_input("--out", out, &[file.to_path_buf()])?;
    if !file.exists() {
        return Err(UsageError(format!("no such file: {}", file.display())).into());
    }
    let scan = undulate::record::recover::recover(file, out)?;
    let lost = if scan.damage.is_empty() {
        "nothing was damaged".to_string()
    } else {
        let all: Vec<&str> = scan.damage.iter().map(|d| d.what.as_str()).collect();
        format!("skipped: {}", all.join("; "))
    };
    say!("wrote {}: {}; {lost}", out.display(), scan.readable());
    Ok(ExitCode::SUCCESS)
}

/// Where a run writes: the recording and, every so many steps, its checkpoint.
struct Output {
    out: PathBuf,
    no_mcap: bool,
    checkpoint_every: Option<u64>,
    /// Where to serve the run live to Foxglove.
    foxglove: Option<std::net::SocketAddr>,
    encoding: Encoding,
    /// Files the run reads (the case file, the checkpoint): never written over.
    inputs: Vec<PathBuf>,
}

/// Whether two paths name the same file (the second need not exist yet).
fn same_file(a: &Path, b: &Path) -> bool {
    let resolve = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = p.canonicalize() {
            return Some(c);
        }
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.canonicalize().ok()?,
            _ => std::env::current_dir().ok()?,
        };
        Some(dir.join(p.file_name()?))
    };
    matches!((resolve(a), resolve(b)), (Some(x), Some(y)) if x == y)
}

/// Refuses an output path that is one of the inputs (exit 2).
fn not_an_input(flag: &str, out: &Path, inputs: &[PathBuf]) -> anyhow::Result<()> {
    match inputs.iter().find(|i| same_file(out, i)) {
        Some(i) => Err(UsageError(format!(
            "{flag} {}: that is an input of this command ({}); choose another path",
            out.display(),
            i.display()
        ))
        .into()),
        None => Ok(()),
    }
}

fn run(sim: Simulation, opts: &Output, rerun: &RerunArgs) -> anyhow::Result<ExitCode> {
    let (out, no_mcap) = (&opts.out, opts.no_mcap);
    let case = sim.case.clone();
    if opts.checkpoint_every == Some(0) {
        return Err(UsageError("--checkpoint-every: an integer >= 1".into()).into());
    }
    let checkpoint = out.with_extension("checkpoint");
    if !no_mcap {
        not_an_input("--out", out, &opts.inputs)?;
    }
    if let Some(rrd) = &rerun.rrd {
        let mut taken = opts.inputs.clone();
        taken.extend((!no_mcap).then(|| out.clone()));
        not_an_input("--rrd", rrd, &taken)?;
    }
    // The viewer sinks first: one that cannot start leaves nothing half-written.
    let mut sinks: Vec<Box<dyn Sink>> = rerun.sinks(&case.name, Some(&case))?;
    sinks.extend(undulate::record::foxglove_live::sink(opts.foxglove, &case)?);
    if !no_mcap {
        sinks.insert(0, Box::new(McapSink::create(out, &case, opts.encoding)?));
    }

    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // Ctrl-C, SIGTERM and SIGHUP alike end the run after the step and close the recording.
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .context("installing the Ctrl-C handler")?;

    let bar = ProgressBar::new(sim.steps);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps, t = {msg} [{elapsed} < {eta}]")
            .expect("valid template"),
    );
    // Grows with the run; nothing is reserved in proportion to the step count.
    let mut history: Vec<StepFigures> = Vec::new();
    // The bending moment over the last period, for its wave speed.
    let period = case.midline().period();
    let dt = sim.dt;
    let period_steps = period.map_or(0, |p| (p / dt).round() as usize);
    let mut moments: std::collections::VecDeque<(f64, Vec<f64>)> = Default::default();
    let mut moment_s: Vec<f64> = Vec::new();
    let started = Instant::now();
    // The run's time ends with its last step; closing the sinks comes after.
    let mut last_step_at = started;
    let outcome = sim.run(
        &mut sinks,
        |rec| {
            history.push(StepFigures::new(
                &rec.loads,
                &rec.recoil,
                rec.drag.as_ref(),
                rec.beam.as_ref(),
                rec.swim.as_ref(),
            ));
            if let Some(b) = &rec.beam {
                moments.push_back((rec.t(), b.m.clone()));
                if moments.len() > period_steps {
                    moments.pop_front();
                }
                moment_s.clone_from(&b.s);
            }
            last_step_at = Instant::now();
            bar.inc(1);
            bar.set_message(format!("{:.3}", rec.t()));
        },
        opts.checkpoint_every.map(|every| Checkpoints {
            every,
            path: checkpoint.clone(),
            encoding: (!opts.no_mcap).then_some(opts.encoding),
        }),
        &stop,
    );
    bar.finish_and_clear();
    let wall = (last_step_at - started).as_secs_f64();
    let outcome = match outcome {
        // The recording could not be kept: the error says so, and where what was written is.
        Err(e) if e.downcast_ref::<WriteFailed>().is_some() => return Err(e),
        outcome => outcome.with_context(|| {
            if no_mcap {
                "the run stopped".to_string()
            } else {
                format!("recording so far kept in {}", out.display())
            }
        })?,
    };
    if history.is_empty() && matches!(outcome, RunOutcome::Interrupted { .. }) {
        eprintln!(
            "interrupted before the first step was done ({:.2} s); the recording holds no step",
            started.elapsed().as_secs_f64()
        );
        return Ok(ExitCode::from(130));
    }

    let sum = summarise(&case, dt, &history);
    let steps = sum.steps;
    let written = if no_mcap {
        "no MCAP written".to_string()
    } else {
        let kb = std::fs::metadata(out).map_or(0, |m| m.len()) as f64 / 1e3;
        let per_step = kb / steps.max(1) as f64;
        format!("{} ({kb:.1} kB, {per_step:.2} kB/step)", out.display())
    };
    let over = if sum.last_period {
        "the last period"
    } else {
        "the run"
    };
    say!(
        "{}: {steps} steps in {wall:.2} s ({:.2} ms/step); mean C_T = {:.6}, mean C_L = {:.6} over {over}; {written}",
        case.name,
        1e3 * wall / steps.max(1) as f64,
        sum.mean_ct,
        sum.mean_cl,
    );
    if !case.is_steady() {
        let (thrust, by_impulse) = (sum.mean_thrust, sum.mean_thrust_impulse);
        say!(
            "forces two ways over {over}: mean thrust {thrust:.6} from the pressure jump and suction, {by_impulse:.6} from the fluid impulse ({:.2}% apart); mean power {:.6}, {}",
            100.0 * (thrust - by_impulse).abs() / thrust.abs().max(by_impulse.abs()),
            sum.mean_power,
            sum.efficiency.map_or(
                "no Froude efficiency (the body does no work on the fluid)".to_string(),
                |e| format!("Froude efficiency thrust U / power = {e:.4}")
            ),
        );
        if let (Some(previous), Some((change, periodic))) = (sum.previous_thrust, sum.periodicity())
        {
            let verdict = if !periodic {
                format!(
                    "not yet periodic: the mean still moves by more than {}% a period; run more periods",
                    100.0 * undulate::summary::PERIODIC_CHANGE
                )
            } else {
                "periodic to that".to_string()
            };
            say!(
                "periodicity: mean thrust {previous:.6} over the period before the last, {:+.2}% to the last ({verdict})",
                100.0 * change,
            );
        }
    }
    if sum.recoil_steps > 0 {
        say!(
            "recoil: amplitude over {over} R = {:.5}, Theta = {:.5} rad; {} steps with recoil at {:.1} panel solves each (a plain step is 1; `undulate bench` times it)",
            sum.recoil_amplitude,
            sum.theta_amplitude,
            sum.recoil_steps,
            sum.mean_solves,
        );
    }
    if let Some(cd) = sum.mean_cd {
        let re = case.boundary_layer.as_ref().map_or(f64::NAN, |b| b.re);
        say!(
            "boundary layer: mean C_D = {cd:.5} over {over} (flat plate, both sides: 2.656/sqrt(Re) = {:.5}); backflow at {} of {} station-steps",
            2.656 / re.sqrt(),
            sum.backflow.0,
            sum.backflow.1,
        );
    }
    if case.recoil.streamwise && sum.recoil_steps > 0 {
        say!(
            "full recoil: R_X = {:.5} at the end (range over {over} {:.5})",
            sum.r_x_end,
            sum.r_x_range,
        );
    }
    if let (Some(speed), Some(swim), Some(period)) = (sum.swim_speed, sum.swim_last, period) {
        // The /swim figures over a period need the step before it (none in a run of one
        // period) and a period over which the body advanced.
        let per_period = if swim.strouhal == 0.0 {
            "Strouhal number and cost of transport: none yet (they need a whole period after the first step over which the body advances; run more than one period)".to_string()
        } else {
            format!(
                "Strouhal number {:.4}, cost of transport {:.4}",
                swim.strouhal, swim.cost_of_transport
            )
        };
        say!(
            "free swimming: self-propelled speed over {over} U = {speed:.5} (reference U = {}), U / (f l) = {:.4} body lengths per tail beat; {per_period}",
            case.speed(),
            speed * period / case.body.l,
        );
    }
    if let (Some(max_m), Some(power)) = (sum.max_moment, sum.mean_beam_power) {
        let (t, m): (Vec<f64>, Vec<Vec<f64>>) = moments.into_iter().unzip();
        // A wave that crosses 0.2 < s < 0.8 in under a twelfth of a period (30 degrees of
        // phase) is reported as standing.
        let speed = period
            .and_then(|p| {
                let c = undulate::beam::wave_speed(&moment_s, &t, &m, 0.2, 0.8, p)?;
                Some(if 0.6 / c.abs() < p / 12.0 {
                    format!("{c:.1} (a standing wave: under 30 degrees of phase along it)")
                } else {
                    format!("{c:.2}")
                })
            })
            .unwrap_or_else(|| "none".to_string());
        say!(
            "beam: max |M| = {max_m:.5} over {over}, M wave speed {speed} (zero crossings on 0.2 < s < 0.8), mean power {power:.5}; tail values after t_r at most {:.1e} of the body's largest",
            sum.beam_tail,
        );
    }
    Ok(match outcome {
        RunOutcome::Completed { .. } => ExitCode::SUCCESS,
        RunOutcome::Interrupted { steps } => {
            eprintln!("interrupted after {steps} steps; the recording is complete up to there");
            ExitCode::from(130)
        }
    })
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.downcast_ref::<std::io::Error>()
        .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
}

/// Writes to standard output; a closed pipe (`| head`) ends the output quietly.
fn print_out(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

fn inspect(rec: &Recording) -> anyhow::Result<ExitCode> {
    use std::fmt::Write;
    let mut out = String::new();
    let topics = rec.topics()?;
    writeln!(out, "topics:")?;
    for (name, t) in &topics {
        writeln!(
            out,
            "  {name:<8} {:>7} messages, t = {:.6} .. {:.6}",
            t.count,
            t.first as f64 * 1e-9,
            t.last as f64 * 1e-9
        )?;
    }
    for (name, meta) in rec.metadata()? {
        writeln!(out, "metadata {name}:")?;
        for (k, v) in meta {
            if v.contains('\n') {
                writeln!(out, "  {k}:")?;
                for line in v.lines() {
                    writeln!(out, "    {line}")?;
                }
            } else {
                writeln!(out, "  {k}: {v}")?;
            }
        }
    }
    writeln!(out, "fields:")?;
    for (name, t) in &topics {
        writeln!(out, "  {name}: {}", t.fields.join(", "))?;
    }
    print_out(&out)?;
    Ok(ExitCode::SUCCESS)
}

/// `undulate validate`: the anchor table as text or JSON, and optionally its figure.
fn validate(
    json: bool,
    plots: Option<&Path>,
    format: undulate::plot::Format,
    groups: &[String],
) -> anyhow::Result<ExitCode> {
    let anchors = if groups.is_empty() {
        undulate::validate::all_anchors()
    } else {
        undulate::validate::anchors_of(groups).map_err(|bad| {
            UsageError(format!(
                "--group {bad}: not an anchor group (one of: {})",
                undulate::validate::group_names().join(", ")
            ))
        })?
    };
    if let Some(dir) = plots {
        for written in undulate::plot::anchors::plot(&anchors, dir, format)? {
            eprintln!("wrote {written}");
        }
    }
    let report = undulate::validate::Report::of(&anchors);
    if json {
        print_out(&format!("{}\n", serde_json::to_string_pretty(&report)?))?;
    } else {
        anchor_table(&anchors);
    }
    Ok(if report.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The anchor table as text.
fn anchor_table(anchors: &[undulate::validate::Anchor]) {
    say!(
        "{:<72} {:>12} {:>12} {:>10} {:>9}  ok",
        "anchor",
        "reference",
        "computed",
        "error",
        "tolerance"
    );
    for a in anchors {
        say!(
            "{:<72} {:>12.6} {:>12.6} {:>10.2e} {:>9.1e}  {}",
            a.name,
            a.reference,
            a.computed,
            a.error,
            a.tolerance,
            if a.passed() { "yes" } else { "NO" }
        );
    }
}

/// `undulate plot`: a recording's figures, or a sweep table's summary figure.
fn plot(
    input: PathBuf,
    out: Option<PathBuf>,
    step: Option<u64>,
    format: undulate::plot::Format,
    x: Option<String>,
    x2: Option<String>,
    y: Option<String>,
) -> anyhow::Result<ExitCode> {
    must_exist(&input)?;
    if input.extension().is_some_and(|e| e == "mcap") {
        let out = out.unwrap_or_else(|| "plots".into());
        not_an_input("--out", &out, std::slice::from_ref(&input))?;
        let opts = undulate::plot::recording::Options { out, step, format };
        for written in undulate::plot::recording::plot(&input, &opts)? {
            say!("wrote {written}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let (Some(x), Some(y), Some(out)) = (x, y, out) else {
        return Err(UsageError(format!(
            "plot {}: give a recording (.mcap), or a sweep table with --x, --y and --out",
            input.display()
        ))
        .into());
    };
    undulate::sweep::plot::plot(&input, &x, x2.as_deref(), &y, &out)?;
    Ok(ExitCode::SUCCESS)
}

/// Wall time of every step of a run into `sinks`, and whether recoil was active.
/// One step's wall time as `bench` sees it, with what the step did.
struct StepTiming {
    secs: f64,
    recoil: bool,
    evaluations: u64,
    /// 3D: the wake's ring rows and rings per row (0 in 2D).
    wake_rows: u64,
    wake_span: u64,
}

fn timed_run(case: &Case, mut sinks: Vec<Box<dyn Sink>>) -> anyhow::Result<Vec<StepTiming>> {
    let sim = Simulation::new(case).map_err(UsageError::from)?;
    let mut out = Vec::new();
    let mut last = Instant::now();
    sim.run(
        &mut sinks,
        |rec| {
            let now = Instant::now();
            out.push(StepTiming {
                secs: (now - last).as_secs_f64(),
                recoil: rec.recoil.active,
                evaluations: rec.recoil.evaluations,
                wake_rows: rec.wake.n_rows,
                wake_span: rec.wake.n_span,
            });
            last = now;
        },
        None,
        &Arc::new(AtomicBool::new(false)),
    )?;
    Ok(out)
}

/// The roll-up's wake-on-wake velocities, direct sum against the treecode, on a wake of
/// 20,000 vortices along a wavy line (the length of a 20,000-step `wagner` run's).
fn bench_wake_summation() {
    use undulate::flow::kernel::{CoreModel, Kernel};
    use undulate::flow::treecode;
    let n = 20_000;
    let pos: Vec<undulate::Vec2> = (0..n)
        .map(|k| {
            let s = k as f64 / n as f64;
            undulate::Vec2::new(400.0 * s, 0.05 * (300.0 * s).sin() + 0.5 * s * s)
        })
        .collect();
    let gamma: Vec<f64> = (0..n).map(|k| 1e-4 / (1.0 + k as f64 / 100.0)).collect();
    let kernel = Kernel {
        model: CoreModel::Rankine,
        radius: 1e-6,
    };
    let timed = |f: &dyn Fn() -> Vec<undulate::Vec2>| {
        let start = Instant::now();
        let v = f();
        (start.elapsed().as_secs_f64(), v)
    };
    let (direct_s, direct) = timed(&|| kernel.velocities(&pos, &pos, &gamma));
    let (tree_s, tree) =
        timed(&|| treecode::velocities(&kernel, &pos, &pos, &gamma, treecode::DEFAULT_TOL));
    let error = largest_difference(&direct, &tree);
    say!(
        "wake roll-up, {n} vortices: direct sum {:.1} ms, treecode {:.1} ms ({:.1}x), largest difference {error:.1e} of the largest velocity",
        1e3 * direct_s,
        1e3 * tree_s,
        direct_s / tree_s
    );
}

/// Cost per step against the size of a 3D ring wake (unique segments of the half wake;
/// the images double the evaluations), from the run's own steps: the direct sum's curve
/// (spec lattice3d.md 8, performance model).
fn bench_wake_cost3d(run: &[StepTiming]) {
    let segments = |s: &StepTiming| {
        let (rows, cols) = (s.wake_rows, s.wake_span);
        if rows == 0 {
            0
        } else {
            (rows + 1) * cols + rows * (cols + 1)
        }
    };
    // Steps 1, 2, 4, 8, ... and the last: each a mean over the 5 steps up to it.
    let mut at: Vec<usize> = (0..)
        .map(|p| 1usize << p)
        .take_while(|&k| k < run.len())
        .collect();
    at.push(run.len());
    let cells: Vec<String> = at
        .iter()
        .map(|&k| {
            let window = &run[k.saturating_sub(5)..k];
            let ms = 1e3 * window.iter().map(|s| s.secs).sum::<f64>() / window.len() as f64;
            format!("{} {:.3}", segments(&run[k - 1]), ms)
        })
        .collect();
    say!(
        "3D cost per step against wake size (wake segments, ms/step): {}",
        cells.join("; ")
    );
}

/// The roll-up's wake-on-wake velocities of a 3D ring wake (images on), direct sum against
/// the treecode at its default opening angle, on rolled-up-like wakes of `cols` rings a row
/// from about 1e3 to 1e5 segments: the time of each (the direct sum measured at every size,
/// once at the largest), the largest difference, where the tree takes over, and the tree's
/// growth exponent between sizes (1 for linear, about 1.1 for S log S).
fn bench_wake_tree3d(cols: usize) {
    use undulate::flow::kernel::{CoreModel, Kernel};
    use undulate::flow::treecode3d;
    let kernel = Kernel {
        model: CoreModel::Rankine,
        radius: 1e-6,
    };
    let timed = |repeats: usize, f: &dyn Fn() -> Vec<undulate::Vec3>| {
        let mut best = f64::INFINITY;
        let mut out = Vec::new();
        for _ in 0..repeats {
            let start = Instant::now();
            out = f();
            best = best.min(start.elapsed().as_secs_f64());
        }
        (best, out)
    };
    let mut measured: Vec<(usize, f64, f64)> = Vec::new();
    let mut cells = Vec::new();
    for target in [
        250, 500, 1_000, 2_000, 4_000, 8_000, 16_000, 32_000, 100_000,
    ] {
        let rows = (target - cols) / (2 * cols + 1);
        let (lattice, gamma) = treecode3d::rolled_up_wake(rows, cols);
        let segs = lattice.segments(&gamma);
        let nodes = &lattice.nodes;
        let repeats = if segs.len() < 20_000 { 3 } else { 1 };
        let (direct_s, direct) = timed(repeats, &|| segs.velocities(&kernel, nodes, true));
        let (tree_s, tree) = timed(3, &|| {
            treecode3d::tree_velocities(&kernel, &segs, nodes, true, treecode3d::THETA)
        });
        let error = largest_difference(&direct, &tree);
        let growth = measured.last().map_or(String::new(), |&(s0, _, t0)| {
            format!(
                ", tree growth S^{:.2}",
                (tree_s / t0).ln() / (segs.len() as f64 / s0 as f64).ln()
            )
        });
        cells.push(format!(
            "{} segments, {} nodes: direct {:.1} ms, tree {:.1} ms ({:.1}x), error {error:.1e}{growth}",
            segs.len(),
            nodes.len(),
            1e3 * direct_s,
            1e3 * tree_s,
            direct_s / tree_s
        ));
        measured.push((segs.len(), direct_s, tree_s));
    }
    let takes_over = measured
        .iter()
        .position(|(_, d, t)| t < d)
        .unwrap_or(measured.len() - 1);
    let ((s0, d0, t0), (s1, d1, t1)) = (measured[takes_over], measured[measured.len() - 1]);
    let exponent = |late: f64, early: f64| (late / early).ln() / (s1 as f64 / s0 as f64).ln();
    say!(
        "3D wake roll-up velocities, direct sum against the treecode (theta {}, {cols} rings a row, images; the direct sum used below {} segments; the direct sum the fastest of 3 below 20,000 segments, measured once above, the tree the fastest of 3):\n  {}\n  the tree is faster from {s0} segments; from there to the largest wake the direct sum grows as S^{:.2}, the tree as S^{:.2}",
        treecode3d::THETA,
        treecode3d::TREE_SEGMENTS,
        cells.join("\n  "),
        exponent(d1, d0),
        exponent(t1, t0)
    );
}

/// Floating-point operations of one target-segment pair in the 3D kernel's velocity sum
/// with images, counted from `Segments::sum_with` (Rankine core): at P, r1, r2, r0 9, r1 x r2
/// 9, |r1 x r2|^2, |r0|^2, |r1|^2, |r2|^2, r0.r1, r0.r2 30, the along-segment factor 5 (2
/// square roots, 2 divisions), the core law 2 (1 division), the end-point mask 1, the
/// coefficient and its vector 4: 60; at RP the same less the 10 that depend on the segment
/// only: 50; the image's reflection 3 and the Gamma-weighted sum 6. 119 for the 2
/// evaluations (P and RP), a square root or a division counted as one.
const KERNEL3D_FLOPS_PER_PAIR: f64 = 119.0;

/// Throughput of the 3D segment kernel (`Segments::velocities` with images) on a wake-like
/// lattice of 200 x 16 rings at its own nodes: segment evaluations (P and its image RP
/// count two) per second, on one thread and on all, and the flop rate from
/// [`KERNEL3D_FLOPS_PER_PAIR`]. The fastest of three.
fn bench_kernel3d() -> anyhow::Result<()> {
    use undulate::flow::kernel::{CoreModel, Kernel};
    use undulate::flow::kernel3d::RingLattice;
    let (rows, cols) = (200, 16);
    let nodes: Vec<undulate::Vec3> = (0..=rows)
        .flat_map(|r| {
            (0..=cols).map(move |c| {
                let x = 0.04 * r as f64;
                undulate::Vec3::new(x, 0.25 * c as f64, 0.05 * (2.0 * x).sin())
            })
        })
        .collect();
    let lattice = RingLattice { rows, cols, nodes };
    let gamma: Vec<f64> = (0..lattice.n_rings())
        .map(|k| 1e-3 * ((k % 7) as f64 - 3.0))
        .collect();
    let segs = lattice.segments(&gamma);
    let kernel = Kernel {
        model: CoreModel::Rankine,
        radius: 1e-3,
    };
    let pairs = (lattice.nodes.len() * segs.len()) as f64;
    let fastest = || -> f64 {
        (0..3)
            .map(|_| {
                let start = Instant::now();
                let v = segs.velocities(&kernel, &lattice.nodes, true);
                std::hint::black_box(v);
                start.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(fastest);
    let all = fastest();
    say!(
        "kernel3d: {} targets x {} segments with images: {:.3e} segment evaluations/s on one thread ({:.2} GFLOP/s at {KERNEL3D_FLOPS_PER_PAIR} flops per pair), {:.3e}/s on {} threads",
        lattice.nodes.len(),
        segs.len(),
        2.0 * pairs / one,
        1e-9 * pairs * KERNEL3D_FLOPS_PER_PAIR / one,
        2.0 * pairs / all,
        rayon::current_num_threads()
    );
    Ok(())
}

/// The cost of a 100 x 80 PIV comparison against the last step of a recording (spec piv.md
/// 7 G4): the "measurement" is the model's own field, so the whole pipeline runs.
fn bench_piv(recording: &Path, dir: &Path) -> anyhow::Result<()> {
    use undulate::piv::compare::{Settings, compare};
    use undulate::piv::grid::{Grid, VectorField};
    use undulate::piv::map::{Direction, Flow, Mapping, Origin};
    let start = Instant::now();
    let snap = Snapshot::open(recording, StepSelector::Last)?;
    let read = start.elapsed().as_secs_f64();
    let (nose_x, nose_z) = (snap.body.x[0], snap.body.z[0]);
    let x: Vec<f64> = (0..100).map(|i| nose_x - 0.2 + 0.022 * i as f64).collect();
    let y: Vec<f64> = (0..80).map(|i| nose_z - 0.6 + 0.015 * i as f64).collect();
    let q = snap.velocity_on_grid(
        &x,
        &y,
        FrameKind::Lab,
        Sampling::Window {
            wx: 0.044,
            wz: 0.03,
        },
    );
    let measured = VectorField {
        grid: Grid { x, y },
        u: q.iter().map(|q| q.x).collect(),
        v: q.iter().map(|q| q.y).collect(),
        valid: vec![true; q.len()],
    };
    let map = Mapping {
        length: snap.case.body.l,
        speed: snap.case.speed(),
        direction: Direction { degrees: 180.0 },
        mirror: false,
        origin: Origin::Nose,
        at: [nose_x, nose_z],
        flow: Flow::Still,
    };
    let start = Instant::now();
    let c = compare(
        &snap,
        &measured,
        &map,
        &Settings::default(),
        0.0,
        vec!["bench".into()],
    )?;
    let compared = start.elapsed().as_secs_f64();
    let start = Instant::now();
    undulate::piv::report::write_all(&c, recording, &dir.join("piv"))?;
    let written = start.elapsed().as_secs_f64();
    say!(
        "PIV comparison 100x80 against step {} ({} vortices): {:.0} ms to read the step, {:.0} ms to sample and compare (RI {:.6}), {:.0} ms to write the outputs",
        snap.step,
        snap.bound_at.len() + snap.wake_at.len(),
        1e3 * read,
        1e3 * compared,
        c.metrics.ri,
        1e3 * written
    );
    Ok(())
}

/// Times a case (repeats: the fastest of three runs of each kind, the machine being shared):
/// per-step cost of recoil steps against the same steps without recoil, and the time the
/// MCAP and Rerun sinks take in the writing thread (the solver's runs beside it).
fn bench(case_arg: &str, set: &[String]) -> anyhow::Result<ExitCode> {
    const REPEATS: usize = 3;
    let case = Case::load(case_arg, set).map_err(UsageError::from)?;
    let dir = std::env::temp_dir().join(format!("undulate-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let ms = |v: &[f64]| 1e3 * v.iter().sum::<f64>() / v.len().max(1) as f64;
    let best = |case: &Case| -> anyhow::Result<Vec<StepTiming>> {
        let mut runs = Vec::new();
        for _ in 0..REPEATS {
            runs.push(timed_run(case, Vec::new())?);
        }
        let total = |r: &Vec<StepTiming>| r.iter().map(|s| s.secs).sum::<f64>();
        Ok(runs
            .into_iter()
            .min_by(|a, b| total(a).total_cmp(&total(b)))
            .expect("REPEATS > 0"))
    };
    let bare = best(&case)?;
    let active: Vec<bool> = bare.iter().map(|s| s.recoil).collect();
    let all: Vec<f64> = bare.iter().map(|s| s.secs).collect();
    say!(
        "{}: {} steps, {:.3} ms/step without sinks",
        case.name,
        bare.len(),
        ms(&all)
    );
    if active.iter().any(|&a| a) {
        let mut plain_case = case.clone();
        plain_case.recoil.enabled = false;
        plain_case.recoil.streamwise = false;
        let plain = best(&plain_case)?;
        let pick = |run: &[StepTiming]| -> Vec<f64> {
            run.iter()
                .zip(&active)
                .filter(|(_, a)| **a)
                .map(|(s, _)| s.secs)
                .collect()
        };
        let (recoil_ms, plain_ms) = (ms(&pick(&bare)), ms(&pick(&plain)));
        let evals: Vec<f64> = bare
            .iter()
            .filter(|s| s.recoil)
            .map(|s| s.evaluations as f64)
            .collect();
        say!(
            "recoil steps: {recoil_ms:.3} ms against {plain_ms:.3} ms for the same steps without recoil: {:.2} plain steps ({:.1} panel solves per step)",
            recoil_ms / plain_ms,
            evals.iter().sum::<f64>() / evals.len() as f64
        );
    }
    if let Some(t0) = case.boundary_layer_start() {
        // Steps after the layer's start exert drag: time them against the inviscid run.
        let (dt, _) = case.timing().map_err(UsageError::from)?;
        let first = (t0 / dt).round() as usize + 1;
        let mut inviscid = case.clone();
        inviscid.boundary_layer = None;
        let without = best(&inviscid)?;
        let after =
            |run: &[StepTiming]| -> Vec<f64> { run.iter().skip(first).map(|s| s.secs).collect() };
        let (with_ms, without_ms) = (ms(&after(&bare)), ms(&after(&without)));
        say!(
            "boundary layer: {with_ms:.3} ms against {without_ms:.3} ms for the same steps without it: {:.3} ms/step for both sides",
            with_ms - without_ms
        );
    }
    let steps = bare.len() as f64;
    let sink_ms = |sink: Box<dyn Sink>| -> anyhow::Result<f64> {
        let spent = Arc::new(std::sync::Mutex::new(0.0));
        let timed = TimedSink {
            inner: sink,
            spent: spent.clone(),
        };
        timed_run(&case, vec![Box::new(timed)])?;
        Ok(1e3 * *spent.lock().expect("not poisoned") / steps)
    };
    let bare_s: f64 = all.iter().sum();
    for (encoding, file) in [
        (Encoding::Json, "bench.mcap"),
        (Encoding::Protobuf, "bench-protobuf.mcap"),
    ] {
        let path = dir.join(file);
        let start = Instant::now();
        let mcap = McapSink::create(&path, &case, encoding)?;
        let ms = sink_ms(Box::new(mcap))?;
        let wall = start.elapsed().as_secs_f64();
        say!(
            "MCAP sink, {encoding:?}: {ms:.3} ms/step in the writing thread (the solver runs a step ahead on its own), {:.0} bytes/step; the run {wall:.3} s against {bare_s:.3} s without sinks ({:+.1}%)",
            std::fs::metadata(&path)?.len() as f64 / steps,
            100.0 * (wall / bare_s - 1.0)
        );
    }
    if case.flow.model == undulate::case::FlowKind::Panels {
        bench_piv(&dir.join("bench.mcap"), &dir)?;
        bench_wake_summation();
    } else if case.flow.model == undulate::case::FlowKind::Lattice {
        bench_wake_cost3d(&bare);
        bench_wake_tree3d(case.flow.n_span.unwrap_or(16));
        bench_kernel3d()?;
    }
    #[cfg(feature = "rerun")]
    {
        use undulate::record::rerun_sink::{RerunSink, Target};
        let views = undulate::record::rerun_sink::Views::of_case(&case);
        let rrd = RerunSink::new(&Target::Save(dir.join("bench.rrd")), &case.name, views)?;
        say!(
            "Rerun sink (.rrd): {:.3} ms/step in the writing thread (encoding goes on in the SDK's threads)",
            sink_ms(Box::new(rrd))?
        );
    }
    std::fs::remove_dir_all(&dir)?;
    Ok(ExitCode::SUCCESS)
}

/// A sink that adds up the time spent in another sink's calls.
struct TimedSink {
    inner: Box<dyn Sink>,
    spent: Arc<std::sync::Mutex<f64>>,
}

impl TimedSink {
    fn timed<T>(&mut self, f: impl FnOnce(&mut dyn Sink) -> T) -> T {
        let start = Instant::now();
        let out = f(self.inner.as_mut());
        *self.spent.lock().expect("not poisoned") += start.elapsed().as_secs_f64();
        out
    }
}

impl Sink for TimedSink {
    fn record(
        &mut self,
        step: &undulate::record::StepRecord,
        due: &undulate::record::Due,
    ) -> anyhow::Result<()> {
        self.timed(|s| s.record(step, due))
    }
    fn finish(&mut self) -> anyhow::Result<()> {
        self.timed(|s| s.finish())
    }
}

/// The largest difference between two velocity fields, on the largest velocity of `direct`.
fn largest_difference<const D: usize>(
    direct: &[nalgebra::SVector<f64, D>],
    other: &[nalgebra::SVector<f64, D>],
) -> f64 {
    let largest = direct.iter().fold(0.0f64, |m, v| m.max(v.norm()));
    let worst = direct
        .iter()
        .zip(other)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).norm()));
    worst / largest
}
