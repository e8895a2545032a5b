//! Running a sweep on a Slurm cluster: one job array, each task one run
//! (`undulate sweep SWEEP.toml --dir DIR --task $SLURM_ARRAY_TASK_ID`).

use super::{Run, Sweep, SweepError};
use anyhow::Context;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `[slurm]` section of a sweep file (each also a flag of `undulate sweep --slurm`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmSection {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` per task, e.g. "00:30:00".
    pub time: Option<String>,
    /// `--mem` per task, e.g. "2G".
    pub mem: Option<String>,
    /// `--account` to charge.
    pub account: Option<String>,
    /// `--cpus-per-task` (the solver's threads); 1 when not given.
    pub cpus: Option<u32>,
    /// Shell lines run before each task, e.g. `module load gcc`.
    #[serde(default)]
    pub setup: Vec<String>,
    /// Further `#SBATCH` options, e.g. `--qos=short`.
    #[serde(default)]
    pub sbatch: Vec<String>,
    /// The `undulate` binary the tasks run (on a filesystem the nodes share) [default:
    /// this binary].
    pub binary: Option<PathBuf>,
}

impl SlurmSection {
    /// This section with the flags that were given put over it.
    pub fn with(mut self, flags: SlurmSection) -> Self {
        macro_rules! over {
            ($($f:ident),*) => { $( if flags.$f.is_some() { self.$f = flags.$f; } )* };
        }
        over!(partition, time, mem, account, cpus, binary);
        self.setup.extend(flags.setup);
        self.sbatch.extend(flags.sbatch);
        self
    }
}

/// Slurm's array list of these indices: ranges joined by commas ("0-3,7,9-11").
pub fn array_list(runs: &[&Run]) -> String {
    let mut idx: Vec<usize> = runs.iter().map(|r| r.index).collect();
    idx.sort_unstable();
    let mut parts = Vec::new();
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && idx[j + 1] == idx[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            idx[i].to_string()
        } else {
            format!("{}-{}", idx[i], idx[j])
        });
        i = j + 1;
    }
    parts.join(",")
}

/// Single-quoted for the shell.
fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The batch script of a job array over `runs`.
pub fn script(sweep: &Sweep, slurm: &SlurmSection, exe: &Path, runs: &[&Run]) -> String {
    let out = sweep.dir.join("slurm");
    let name = sweep
        .dir
        .file_name()
        .map_or("sweep".into(), |n| n.to_string_lossy());
    let mut s = String::from("#!/bin/bash\n");
    let mut opt = |o: String| s.push_str(&format!("#SBATCH {o}\n"));
    opt(format!("--job-name=undulate-{name}"));
    opt(format!("--array={}", array_list(runs)));
    opt(format!("--output={}/%A_%a.out", out.display()));
    opt(format!("--cpus-per-task={}", slurm.cpus.unwrap_or(1)));
    for (flag, v) in [
        ("partition", &slurm.partition),
        ("time", &slurm.time),
        ("mem", &slurm.mem),
        ("account", &slurm.account),
    ] {
        if let Some(v) = v {
            opt(format!("--{flag}={v}"));
        }
    }
    for o in &slurm.sbatch {
        opt(o.clone());
    }
    for line in &slurm.setup {
        s.push_str(line);
        s.push('\n');
    }
    s.push_str("export RAYON_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n");
    s.push_str(&format!(
        "exec {} sweep {} --dir {} --task \"$SLURM_ARRAY_TASK_ID\"\n",
        quoted(&exe.display().to_string()),
        quoted(&sweep.file.display().to_string()),
        quoted(&sweep.dir.display().to_string()),
    ));
    s
}

/// Submits one job array over `runs` with `sbatch` (waiting for it to end with `wait`);
/// the job id. The script is kept in `<dir>/slurm/`, the job ids in `<dir>/slurm/jobs`.
pub fn submit(
    sweep: &Sweep,
    slurm: &SlurmSection,
    runs: &[&Run],
    wait: bool,
) -> anyhow::Result<String> {
    let exe = match &slurm.binary {
        Some(b) => b.clone(),
        None => std::env::current_exe().context("finding this binary")?,
    };
    if !exe.is_file() {
        return Err(SweepError(format!("slurm.binary: no file {}", exe.display())).into());
    }
    let dir = sweep.dir.join("slurm");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let n = std::fs::read_dir(&dir)?
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.file_name().to_string_lossy().starts_with("array-"))
        })
        .count();
    let path = dir.join(format!("array-{n}.sh"));
    std::fs::write(&path, script(sweep, slurm, &exe, runs))?;
    let mut cmd = Command::new("sbatch");
    cmd.arg("--parsable");
    if wait {
        cmd.arg("--wait");
    }
    let out = cmd.arg(&path).output().map_err(|e| {
        SweepError(format!(
            "--slurm: cannot run sbatch ({e}); is Slurm installed here?"
        ))
    })?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let job = stdout.trim().split(';').next().unwrap_or("").to_string();
    if !job.is_empty() {
        use std::io::Write;
        let mut jobs = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(dir.join("jobs"))?;
        writeln!(jobs, "{job}")?;
    }
    // With --wait, sbatch exits non-zero when a task failed: status says which.
    if job.is_empty() || (!out.status.success() && !wait) {
        anyhow::bail!(
            "sbatch {} failed: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(job)
}
