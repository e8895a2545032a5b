//! Parameter sweeps: the sweep file, its expansion into named runs over any `--set` key (a
//! grid product and zipped lists), and the state of each run in the sweep's directory.
//!
//! A sweep directory holds `runs/<name>.mcap` (the recording), `runs/<name>.log` (the run's
//! output) and `runs/<name>.exit` (its exit code, written when it ends). A run is done when
//! it exited 0 and its recording opens cleanly with the reader (closed, indexed, every CRC
//! right): a run stopped by a signal closes its recording cleanly but exits 130.

pub mod cli;
pub mod collect;
pub mod local;
pub mod plot;
pub mod slurm;

use crate::case::Case;
use crate::record::reader::Recording;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A sweep file or flag the user can fix: one line naming the field (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct SweepError(pub String);

/// The sweep file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    /// Built-in case name or case TOML file (relative to the sweep file).
    base: String,
    /// Where the runs go (relative to the sweep file).
    dir: Option<PathBuf>,
    /// Overrides applied to every run.
    #[serde(default)]
    set: BTreeMap<String, toml::Spanned<toml::Value>>,
    /// The product of these lists.
    #[serde(default)]
    grid: BTreeMap<String, toml::Spanned<toml::Value>>,
    /// Lists of one length, taken together.
    #[serde(default)]
    zip: BTreeMap<String, toml::Spanned<toml::Value>>,
    #[serde(default)]
    slurm: slurm::SlurmSection,
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Position in the expansion (the Slurm array index).
    pub index: usize,
    /// Stable, readable name: `0003-omega=11.35-A=0.01`.
    pub name: String,
    /// The swept keys and their values.
    pub params: Vec<(String, toml::Value)>,
}

/// A sweep: the base case, the fixed overrides and the runs.
#[derive(Debug)]
pub struct Sweep {
    /// The sweep file (absolute).
    pub file: PathBuf,
    /// The base case as `undulate run` takes it (a name, or an absolute path).
    pub base: String,
    /// The sweep directory (absolute).
    pub dir: PathBuf,
    /// `key=value` overrides of every run.
    pub fixed: Vec<String>,
    /// The swept keys in the order of the file.
    pub keys: Vec<String>,
    pub runs: Vec<Run>,
    pub slurm: slurm::SlurmSection,
}

/// Where a run stands.
#[derive(Clone, Debug, PartialEq)]
pub enum RunState {
    /// Its recording closed cleanly.
    Done,
    /// It ended without a clean recording: exit code and the last line of its log.
    Failed(String),
    /// It started and has not ended (running, or killed before it could say so).
    Started,
    /// Never started.
    Missing,
}

/// Values of one table in the order they are written in the file.
fn in_file_order(
    section: &str,
    table: BTreeMap<String, toml::Spanned<toml::Value>>,
) -> Vec<(String, toml::Value)> {
    let mut v: Vec<_> = table.into_iter().collect();
    v.sort_by_key(|(_, s)| s.span().start);
    v.into_iter()
        .map(|(k, s)| (format!("{section}{k}"), s.into_inner()))
        .collect()
}

/// The list a swept key gives, or the error naming it.
fn values(key: &str, value: toml::Value) -> Result<Vec<toml::Value>, SweepError> {
    match value {
        toml::Value::Array(v) if v.is_empty() => Err(SweepError(format!(
            "{key}: an empty list (give at least one value)"
        ))),
        toml::Value::Array(v) => match v.iter().find(|x| x.is_array() || x.is_table()) {
            Some(_) => Err(SweepError(format!(
                "{key}: a list of numbers, strings or booleans"
            ))),
            None => Ok(v),
        },
        _ => Err(SweepError(format!(
            "{key}: a list of values, e.g. [1.0, 2.0]"
        ))),
    }
}

/// A value as `--set` takes it.
fn set_text(v: &toml::Value) -> String {
    v.to_string()
}

/// A value as a run name shows it: strings without quotes, unsafe characters as `_`.
fn name_text(v: &toml::Value) -> String {
    let text = match v {
        toml::Value::String(s) => s.clone(),
        v => v.to_string(),
    };
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._+-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Sweep {
    /// Reads and expands a sweep file; `dir` overrides the file's directory. Every run's
    /// case is loaded once here, so an unknown key or a bad value fails before anything runs.
    pub fn load(path: &Path, dir: Option<&Path>) -> Result<Sweep, SweepError> {
        let shown = path.display();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SweepError(format!("cannot read sweep file {shown}: {e}")))?;
        let f: SweepFile =
            toml::from_str(&text).map_err(|e| SweepError(format!("{shown}: {}", e.message())))?;
        let file = std::path::absolute(path).map_err(|e| SweepError(format!("{shown}: {e}")))?;
        let beside = file.parent().unwrap_or(Path::new("/")).to_path_buf();
        let base = if crate::case::builtin(&f.base).is_some() {
            f.base.clone()
        } else {
            beside.join(&f.base).display().to_string()
        };
        let dir = match (dir, &f.dir) {
            (Some(d), _) => {
                std::path::absolute(d).map_err(|e| SweepError(format!("--dir: {e}")))?
            }
            (None, Some(d)) => beside.join(d),
            (None, None) => file.with_extension(""),
        };
        let fixed: Vec<String> = in_file_order("", f.set)
            .iter()
            .map(|(k, v)| format!("{k}={}", set_text(v)))
            .collect();
        let grid = in_file_order("grid.", f.grid);
        let zip = in_file_order("zip.", f.zip);
        let mut axes: Vec<(String, Vec<toml::Value>)> = Vec::new();
        for (key, value) in grid {
            let v = values(&key, value)?;
            axes.push((key["grid.".len()..].to_string(), v));
        }
        let mut zipped: Vec<(String, Vec<toml::Value>)> = Vec::new();
        for (key, value) in zip {
            let v = values(&key, value)?;
            if let Some((first, w)) = zipped.first()
                && w.len() != v.len()
            {
                return Err(SweepError(format!(
                    "{key}: {} values, but zip.{first} has {} (zipped lists have one length)",
                    v.len(),
                    w.len()
                )));
            }
            zipped.push((key["zip.".len()..].to_string(), v));
        }
        let keys: Vec<String> = axes.iter().chain(&zipped).map(|(k, _)| k.clone()).collect();
        for (i, k) in keys.iter().enumerate() {
            if keys[..i].contains(k)
                || fixed
                    .iter()
                    .any(|f| f.split_once('=').unwrap().0 == k.as_str())
            {
                return Err(SweepError(format!(
                    "{k}: given twice (in two of [set], [grid], [zip])"
                )));
            }
        }
        let runs = expand(&axes, &zipped, &keys);
        let sweep = Sweep {
            file,
            base,
            dir,
            fixed,
            keys,
            runs,
            slurm: f.slurm,
        };
        for run in &sweep.runs {
            Case::load(&sweep.base, &sweep.overrides(run))
                .map_err(|e| SweepError(format!("{shown}: run {}: {}", run.name, e.0)))?;
        }
        Ok(sweep)
    }

    /// The `--set` overrides of a run: the fixed ones, then its swept values.
    pub fn overrides(&self, run: &Run) -> Vec<String> {
        let swept = run
            .params
            .iter()
            .map(|(k, v)| format!("{k}={}", set_text(v)));
        self.fixed.iter().cloned().chain(swept).collect()
    }

    /// A run's recording.
    pub fn recording(&self, run: &Run) -> PathBuf {
        self.file_of(run, "mcap")
    }

    /// A run's file with this extension in `runs/`.
    fn file_of(&self, run: &Run, ext: &str) -> PathBuf {
        self.dir.join("runs").join(format!("{}.{ext}", run.name))
    }

    /// Where a run stands, from its files.
    pub fn state(&self, run: &Run) -> RunState {
        let exit = std::fs::read_to_string(self.file_of(run, "exit")).ok();
        if exit.as_deref().is_some_and(|c| c.trim() == "0")
            && Recording::open(&self.recording(run)).is_ok()
        {
            return RunState::Done;
        }
        let log = std::fs::read_to_string(self.file_of(run, "log")).ok();
        let last = log
            .as_deref()
            .and_then(|l| l.lines().rev().find(|l| !l.trim().is_empty()))
            .unwrap_or("")
            .to_string();
        match (exit, log) {
            (Some(code), _) => RunState::Failed(format!("exit {}: {last}", code.trim())),
            (None, Some(_)) => RunState::Started,
            (None, None) => RunState::Missing,
        }
    }

    /// The run with this index (`--task`).
    pub fn task(&self, index: usize) -> Result<&Run, SweepError> {
        self.runs.get(index).ok_or_else(|| {
            SweepError(format!(
                "--task {index}: the sweep has runs 0 to {}",
                self.runs.len().saturating_sub(1)
            ))
        })
    }

    /// Runs one run with the `undulate` binary `exe` (a process of its own, as `undulate run`
    /// with the run's overrides): output to its log, exit code to its `.exit` file.
    pub fn run_one(&self, exe: &Path, run: &Run, threads: Option<usize>) -> anyhow::Result<bool> {
        let log_path = self.file_of(run, "log");
        std::fs::create_dir_all(self.dir.join("runs"))?;
        for stale in ["exit", "mcap"] {
            let _ = std::fs::remove_file(self.file_of(run, stale));
        }
        let log = std::fs::File::create(&log_path)?;
        let mut cmd = Command::new(exe);
        cmd.arg("run")
            .arg(&self.base)
            .arg("--out")
            .arg(self.recording(run));
        for kv in self.overrides(run) {
            cmd.arg("--set").arg(kv);
        }
        if let Some(n) = threads
            && std::env::var_os("RAYON_NUM_THREADS").is_none()
        {
            cmd.env("RAYON_NUM_THREADS", n.to_string());
        }
        let status = cmd
            .stdout(log.try_clone()?)
            .stderr(log)
            .status()
            .map_err(|e| anyhow::anyhow!("starting {}: {e}", exe.display()))?;
        let code = status
            .code()
            .map_or_else(|| "signal".to_string(), |c| c.to_string());
        std::fs::write(self.file_of(run, "exit"), format!("{code}\n"))?;
        Ok(self.state(run) == RunState::Done)
    }

    /// The runs not done (for `--resume`), or all of them.
    pub fn to_run(&self, resume: bool) -> Vec<&Run> {
        self.runs
            .iter()
            .filter(|r| !resume || self.state(r) != RunState::Done)
            .collect()
    }

    /// `status`: one line per run that is not done and a count of each state; whether all
    /// are done.
    pub fn status(&self) -> (String, bool) {
        use std::fmt::Write;
        let mut out = String::new();
        let (mut done, mut failed, mut started, mut missing) = (0, 0, 0, 0);
        for run in &self.runs {
            match self.state(run) {
                RunState::Done => done += 1,
                RunState::Failed(why) => {
                    failed += 1;
                    let _ = writeln!(out, "failed  {:>4} {}  ({why})", run.index, run.name);
                }
                RunState::Started => {
                    started += 1;
                    let _ = writeln!(out, "started {:>4} {}", run.index, run.name);
                }
                RunState::Missing => missing += 1,
            }
        }
        let _ = writeln!(
            out,
            "{}: {} runs: {done} done, {failed} failed, {started} started (running or killed), {missing} not started",
            self.dir.display(),
            self.runs.len()
        );
        (out, done == self.runs.len())
    }
}

/// The runs of a grid product (the first key slowest) times the zipped rows (fastest).
fn expand(
    axes: &[(String, Vec<toml::Value>)],
    zipped: &[(String, Vec<toml::Value>)],
    keys: &[String],
) -> Vec<Run> {
    let mut rows: Vec<Vec<toml::Value>> = vec![vec![]];
    for (_, values) in axes {
        rows = rows
            .into_iter()
            .flat_map(|row| {
                values.iter().map(move |v| {
                    let mut r = row.clone();
                    r.push(v.clone());
                    r
                })
            })
            .collect();
    }
    let zip_rows = zipped.first().map_or(1, |(_, v)| v.len());
    // Short names (the last part of the key) unless two swept keys share one.
    let short: Vec<&str> = keys
        .iter()
        .map(|k| k.rsplit('.').next().unwrap_or(k))
        .collect();
    let label = |i: usize| {
        if short.iter().filter(|s| **s == short[i]).count() > 1 {
            keys[i].as_str()
        } else {
            short[i]
        }
    };
    let mut runs = Vec::new();
    for row in &rows {
        for z in 0..zip_rows {
            let mut values = row.clone();
            values.extend(zipped.iter().map(|(_, v)| v[z].clone()));
            let index = runs.len();
            let mut name = format!("{index:04}");
            for (i, v) in values.iter().enumerate() {
                name.push_str(&format!("-{}={}", label(i), name_text(v)));
            }
            runs.push(Run {
                index,
                name,
                params: keys.iter().cloned().zip(values).collect(),
            });
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> Result<Sweep, SweepError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.toml");
        std::fs::write(&path, text).unwrap();
        Sweep::load(&path, None)
    }

    /// The grid is a product in the file's order (first key slowest), zipped lists go
    /// together, names are stable and readable.
    #[test]
    fn grid_and_zip_expand_in_file_order() {
        let s = load(
            "base = \"eel-recoil\"\n[grid]\n\"motion.omega\" = [11.35, 12.0]\n\"motion.A\" = [0.004, 0.006, 0.008]\n\
             [zip]\n\"body.N\" = [40, 50]\n\"time.steps_per_period\" = [40, 50]\n",
        )
        .unwrap();
        assert_eq!(s.runs.len(), 12);
        assert_eq!(
            s.runs[0].name,
            "0000-omega=11.35-A=0.004-N=40-steps_per_period=40"
        );
        assert_eq!(
            s.runs[3].name,
            "0003-omega=11.35-A=0.006-N=50-steps_per_period=50"
        );
        assert_eq!(
            s.runs[11].name,
            "0011-omega=12.0-A=0.008-N=50-steps_per_period=50"
        );
        assert_eq!(
            s.overrides(&s.runs[6])[..2],
            ["motion.omega=12.0".to_string(), "motion.A=0.004".into()]
        );
    }

    /// Bad sweep files name the field.
    #[test]
    fn bad_sweep_files_name_the_field() {
        let err = |t: &str| load(t).unwrap_err().0;
        let e = err("base = \"eel-recoil\"\n[grid]\n\"motion.omegax\" = [1.0]\n");
        assert!(e.contains("omegax"), "{e}");
        let e = err("base = \"eel-recoil\"\n[grid]\n\"motion.A\" = []\n");
        assert!(e.contains("grid.motion.A: an empty list"), "{e}");
        let e =
            err("base = \"eel-recoil\"\n[zip]\n\"motion.A\" = [0.1, 0.2]\n\"motion.k\" = [1.0]\n");
        assert!(
            e.contains("zip.motion.k: 1 values, but zip.motion.A has 2"),
            "{e}"
        );
        let e = err("base = \"eel-recoil\"\ngrids = 1\n");
        assert!(e.contains("grids"), "{e}");
    }
}
