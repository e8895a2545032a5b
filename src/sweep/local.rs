//! Running a sweep's runs on this machine, several at once.

use super::{Run, Sweep};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Runs `runs` with `jobs` at a time (each a process of the binary `exe`, its solver given
/// an equal share of the cores) until `stop`; prints one line as each ends; the names of
/// those that failed.
pub fn run_all(
    sweep: &Sweep,
    exe: &Path,
    runs: &[&Run],
    jobs: usize,
    stop: &AtomicBool,
) -> Vec<String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = (cores / jobs.max(1)).max(1);
    let next = AtomicUsize::new(0);
    let failed = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, runs.len().max(1)) {
            scope.spawn(|| {
                while let Some(run) = runs.get(next.fetch_add(1, Ordering::Relaxed)) {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let ok = sweep.run_one(exe, run, Some(threads));
                    let what = match &ok {
                        Ok(true) => "done".to_string(),
                        Ok(false) => {
                            format!("FAILED (see {})", sweep.file_of(run, "log").display())
                        }
                        Err(e) => format!("FAILED: {e:#}"),
                    };
                    println!("{} {what}", run.name);
                    if !matches!(ok, Ok(true)) {
                        failed.lock().unwrap().push(run.name.clone());
                    }
                }
            });
        }
    });
    let mut failed = failed.into_inner().unwrap();
    failed.sort();
    failed
}
