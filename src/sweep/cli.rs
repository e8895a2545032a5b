//! `undulate sweep`: run a sweep locally or on Slurm, follow it, collect its table.

use super::slurm::{self, SlurmSection};
use super::{RunState, Sweep, SweepError, collect, local};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// `undulate sweep SWEEP.toml [--jobs N | --slurm] [--resume]`, `status DIR`, `collect DIR`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    /// The sweep file (TOML: base, [set], [grid], [zip], [slurm]).
    #[arg(required = true)]
    pub file: Option<PathBuf>,
    /// The sweep directory [default: the file's `dir`, else the file's path without .toml].
    #[arg(long)]
    pub dir: Option<PathBuf>,
    /// Runs at once on this machine.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Submit one Slurm job array (each task one run) instead of running here.
    #[arg(long)]
    pub slurm: bool,
    /// Run only the runs that are not done (missing, failed, killed).
    #[arg(long)]
    pub resume: bool,
    /// Run the run with this index only (what each Slurm array task does).
    #[arg(long, conflicts_with_all = ["slurm", "resume"])]
    pub task: Option<usize>,
    /// Print the runs and their overrides; run nothing.
    #[arg(long)]
    pub list: bool,
    /// With --slurm: wait until the job array has ended (sbatch --wait).
    #[arg(long, requires = "slurm")]
    pub wait: bool,
    /// Slurm partition [default: the sweep file's slurm.partition].
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// Slurm time limit per task, e.g. 00:30:00.
    #[arg(long, requires = "slurm")]
    pub time: Option<String>,
    /// Slurm memory per task, e.g. 2G.
    #[arg(long, requires = "slurm")]
    pub mem: Option<String>,
    /// Slurm account.
    #[arg(long, requires = "slurm")]
    pub account: Option<String>,
    /// CPUs per Slurm task (the solver's threads).
    #[arg(long, requires = "slurm")]
    pub cpus: Option<u32>,
}

/// Following a sweep.
#[derive(clap::Subcommand)]
pub enum SweepAction {
    /// Runs done, failed (with the last line of their log), started, not started.
    Status {
        /// The sweep directory (or the sweep file).
        dir: PathBuf,
    },
    /// Write <dir>/results.csv and <dir>/results.parquet: every run's parameters and
    /// summary figures.
    Collect {
        /// The sweep directory (or the sweep file).
        dir: PathBuf,
    },
}

/// The file in a sweep directory that names its sweep file.
const POINTER: &str = "sweep.path";

/// The sweep of a directory (through the file it names) or of a sweep file.
fn open(path: &Path) -> Result<Sweep, SweepError> {
    if path.is_file() {
        return Sweep::load(path, None);
    }
    let pointer = path.join(POINTER);
    let file = std::fs::read_to_string(&pointer).map_err(|_| {
        SweepError(format!(
            "{}: not a sweep file nor a sweep directory (no {POINTER} in it)",
            path.display()
        ))
    })?;
    Sweep::load(Path::new(file.trim()), Some(path))
}

/// Runs `undulate sweep`.
pub fn dispatch(args: SweepArgs) -> anyhow::Result<ExitCode> {
    match args.action {
        Some(SweepAction::Status { dir }) => {
            let (text, _) = open(&dir)?.status();
            print!("{text}");
            Ok(ExitCode::SUCCESS)
        }
        Some(SweepAction::Collect { dir }) => {
            let sweep = open(&dir)?;
            let (csv, parquet, table) = collect::collect(&sweep)?;
            let (text, all) = sweep.status();
            if !all {
                eprint!("{text}");
            }
            println!(
                "{} rows: {} and {}",
                table.len(),
                csv.display(),
                parquet.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        None => run(args),
    }
}

fn run(args: SweepArgs) -> anyhow::Result<ExitCode> {
    let file = args.file.clone().expect("clap requires the sweep file");
    let sweep = Sweep::load(&file, args.dir.as_deref())?;
    if args.jobs == 0 {
        return Err(SweepError("--jobs: an integer >= 1".into()).into());
    }
    if args.list {
        for run in &sweep.runs {
            println!("{} {}", run.name, sweep.overrides(run).join(" "));
        }
        return Ok(ExitCode::SUCCESS);
    }
    // The runs stop themselves on Ctrl-C / SIGTERM (closing their recordings); this
    // process waits for them, records how they ended and starts no more.
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))?;
    let exe = std::env::current_exe()?;
    if let Some(index) = args.task {
        let run = sweep.task(index)?;
        let ok = sweep.run_one(&exe, run, None)?;
        return Ok(if ok {
            ExitCode::SUCCESS
        } else {
            ExitCode::FAILURE
        });
    }
    std::fs::create_dir_all(&sweep.dir)?;
    std::fs::write(
        sweep.dir.join(POINTER),
        format!("{}\n", sweep.file.display()),
    )?;
    let runs = sweep.to_run(args.resume);
    if runs.is_empty() {
        println!("all {} runs are done", sweep.runs.len());
        return Ok(ExitCode::SUCCESS);
    }
    if args.slurm {
        let flags = SlurmSection {
            partition: args.partition,
            time: args.time,
            mem: args.mem,
            account: args.account,
            cpus: args.cpus,
            ..Default::default()
        };
        let settings = sweep.slurm.clone().with(flags);
        let job = slurm::submit(&sweep, &settings, &runs, args.wait)?;
        println!(
            "submitted job {job}: {} tasks (array {}); follow with `undulate sweep status {}`",
            runs.len(),
            slurm::array_list(&runs),
            sweep.dir.display()
        );
        if !args.wait {
            return Ok(ExitCode::SUCCESS);
        }
        let failed = runs
            .iter()
            .filter(|r| sweep.state(r) != RunState::Done)
            .count();
        return Ok(report(&sweep, failed));
    }
    let failed = local::run_all(&sweep, &exe, &runs, args.jobs, &stop);
    Ok(report(&sweep, failed.len()))
}

/// The status after runs ended: success when none failed.
fn report(sweep: &Sweep, failed: usize) -> ExitCode {
    if failed == 0 {
        return ExitCode::SUCCESS;
    }
    let (text, _) = sweep.status();
    eprint!("{text}");
    eprintln!("{failed} runs failed; rerun them with --resume");
    ExitCode::FAILURE
}
