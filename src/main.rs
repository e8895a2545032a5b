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
use undulate::record::mcap_sink::McapSink;
use undulate::record::reader::{Recording, export_csv};
use undulate::record::{Sink, schemas};
use undulate::sim::{RunOutcome, Simulation};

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
    },
    /// Summarise a recording: topics, message counts, time range, case, fields.
    Inspect { file: PathBuf },
    /// Write the scalar fields of one topic as CSV to standard output.
    Export {
        file: PathBuf,
        #[arg(long, default_value = "/loads")]
        topic: String,
        /// Comma-separated field names [default: every scalar field].
        #[arg(long, value_delimiter = ',')]
        fields: Vec<String>,
        /// CSV output (the only format so far).
        #[arg(long, default_value_t = true)]
        csv: bool,
    },
    /// Regenerate the JSON Schemas of the message types.
    Schemas {
        #[arg(long, default_value = "schemas")]
        out: PathBuf,
    },
    /// Run the validation anchors and print reference, computed and error.
    Validate,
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
            if e.downcast_ref::<UsageError>().is_some() {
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
                println!("{name:<14} {}", case.description);
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Run { case, out, set } => run(&case, out, &set),
        Command::Inspect { file } => inspect(&open_recording(&file)?),
        Command::Export {
            file,
            topic,
            fields,
            csv: _,
        } => {
            let rec = open_recording(&file)?;
            let stdout = std::io::stdout();
            export_csv(&rec, &topic, &fields, &mut stdout.lock())
                .map_err(|e| UsageError(format!("{e:#}")))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Schemas { out } => {
            for path in schemas::write_all(&out)? {
                println!("wrote {path}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate => validate(),
    }
}

fn open_recording(file: &Path) -> anyhow::Result<Recording> {
    if !file.exists() {
        return Err(UsageError(format!("no such file: {}", file.display())).into());
    }
    Recording::open(file).map_err(|e| UsageError(format!("{e:#}")).into())
}

fn run(case_arg: &str, out: Option<PathBuf>, set: &[String]) -> anyhow::Result<ExitCode> {
    let case = Case::load(case_arg, set).map_err(UsageError::from)?;
    let mut sim = Simulation::new(&case).map_err(UsageError::from)?;
    let out =
        out.unwrap_or_else(|| PathBuf::from("recordings").join(format!("{}.mcap", case.name)));
    let mut sinks: Vec<Box<dyn Sink>> = vec![Box::new(McapSink::create(&out, &case.to_toml())?)];

    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .context("installing the Ctrl-C handler")?;

    let bar = ProgressBar::new(sim.steps);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps, t = {msg} [{elapsed} < {eta}]")
            .expect("valid template"),
    );
    let mut history: Vec<(f64, f64, f64)> = Vec::with_capacity(sim.steps as usize);
    let started = Instant::now();
    let outcome = sim.run(
        &mut sinks,
        |rec| {
            history.push((rec.t(), rec.loads.cl, rec.loads.ct));
            bar.inc(1);
            bar.set_message(format!("{:.3}", rec.t()));
        },
        &stop,
    );
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let outcome = outcome.with_context(|| format!("recording so far kept in {}", out.display()))?;

    let per = case
        .midline()
        .period()
        .map(|p| (p / sim.dt).round() as usize)
        .filter(|&n| n > 0 && n <= history.len());
    let window = &history[history.len() - per.unwrap_or(history.len())..];
    let mean = |f: fn(&(f64, f64, f64)) -> f64| {
        window.iter().map(f).sum::<f64>() / window.len().max(1) as f64
    };
    let size = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    let steps = history.len();
    println!(
        "{}: {steps} steps in {wall:.2} s ({:.2} ms/step); mean C_T = {:.6}, mean C_L = {:.6} over {}; {} ({:.1} kB, {:.2} kB/step)",
        case.name,
        1e3 * wall / steps.max(1) as f64,
        mean(|h| h.2),
        mean(|h| h.1),
        if per.is_some() {
            "the last period"
        } else {
            "the run"
        },
        out.display(),
        size as f64 / 1e3,
        size as f64 / 1e3 / steps.max(1) as f64,
    );
    Ok(match outcome {
        RunOutcome::Completed { .. } => ExitCode::SUCCESS,
        RunOutcome::Interrupted { steps } => {
            eprintln!("interrupted after {steps} steps; the recording is complete up to there");
            ExitCode::from(130)
        }
    })
}

fn inspect(rec: &Recording) -> anyhow::Result<ExitCode> {
    let topics = rec.topics()?;
    println!("topics:");
    for (name, t) in &topics {
        println!(
            "  {name:<8} {:>7} messages, t = {:.6} .. {:.6}",
            t.count,
            t.first as f64 * 1e-9,
            t.last as f64 * 1e-9
        );
    }
    for (name, meta) in rec.metadata()? {
        println!("metadata {name}:");
        for (k, v) in meta {
            if v.contains('\n') {
                println!("  {k}:");
                for line in v.lines() {
                    println!("    {line}");
                }
            } else {
                println!("  {k}: {v}");
            }
        }
    }
    println!("fields:");
    for (name, t) in &topics {
        println!("  {name}: {}", t.fields.join(", "));
    }
    Ok(ExitCode::SUCCESS)
}

fn validate() -> anyhow::Result<ExitCode> {
    let anchors = undulate::validate::all_anchors();
    println!(
        "{:<72} {:>12} {:>12} {:>10} {:>9}  ok",
        "anchor", "reference", "computed", "error", "tolerance"
    );
    for a in &anchors {
        println!(
            "{:<72} {:>12.6} {:>12.6} {:>10.2e} {:>9.1e}  {}",
            a.name,
            a.reference,
            a.computed,
            a.error,
            a.tolerance,
            if a.passed() { "yes" } else { "NO" }
        );
    }
    Ok(if anchors.iter().all(|a| a.passed()) {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
