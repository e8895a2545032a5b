//! Running built-in cases in the simulation tests.

use undulate::case::Case;
use undulate::record::StepRecord;
use undulate::sim::run_collect;

/// Loads built-in case `name` with `key=value` overrides and runs it to the end.
pub fn run(name: &str, set: &[&str]) -> (Case, Vec<StepRecord>) {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let case = Case::load(name, &set).unwrap();
    let recs = run_collect(&case).unwrap();
    (case, recs)
}

/// Steps in one period of the case's motion.
pub fn steps_per_period(case: &Case) -> usize {
    let (dt, _) = case.timing().unwrap();
    (case.midline().period().unwrap() / dt).round() as usize
}
