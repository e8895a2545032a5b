//! The `case` metadata record (issue 13, item 4): the resolved case names the time step, the
//! number of steps and every default in use, with the program version and git commit; the
//! resolved TOML, run again, reproduces the run message for message.

mod common;

use common::undulate_ok;
use std::path::Path;
use std::process::Command;
use undulate::case::{BUILTIN, Case};
use undulate::record::reader::{Item, Recording};
use undulate::record::topics::TOPICS;
use undulate::sim::Simulation;

/// Every built-in case: its resolved form gives dt and steps explicitly with the same bits,
/// the suction fraction in use, parses back to itself, is its own resolution, and runs (in
/// lockstep with the original, through every switch-on and 50 steps past it, or the whole
/// run when shorter) to the same message bytes on every topic.
#[test]
fn resolved_builtin_cases_rerun_to_the_same_messages() {
    for (name, _) in BUILTIN {
        let case = Case::load(name, &[]).unwrap();
        let resolved = case.resolved().unwrap();
        let (dt, steps) = case.timing().unwrap();
        assert_eq!(
            resolved.time.dt.map(f64::to_bits),
            Some(dt.to_bits()),
            "{name}"
        );
        assert_eq!(resolved.time.steps, Some(steps), "{name}");
        let t = &resolved.time;
        assert!(t.periods.is_none() && t.t_end.is_none() && t.steps_per_period.is_none());
        assert_eq!(resolved.suction.a, Some(case.suction_fraction()), "{name}");
        let parsed = Case::parse(&resolved.to_toml(), &[]).unwrap();
        assert_eq!(
            parsed, resolved,
            "{name}: the resolved TOML does not parse back"
        );
        assert_eq!(
            parsed.resolved().unwrap(),
            resolved,
            "{name}: not idempotent"
        );

        let (mut a, mut b) = (
            Simulation::new(&case).unwrap(),
            Simulation::new(&parsed).unwrap(),
        );
        assert_eq!(a.steps, b.steps);
        for step in 1..=common::steps_past_switch_ons(&case, 50) {
            let (ra, rb) = (a.advance().unwrap(), b.advance().unwrap());
            for topic in &TOPICS {
                let (ja, jb) = (ra.json(topic.id), rb.json(topic.id));
                assert_eq!(
                    ja.map(Result::unwrap),
                    jb.map(Result::unwrap),
                    "{name}: {} differs at step {step}",
                    topic.topic
                );
            }
        }
    }
}

/// The raw message bytes of a recording by topic, and its `case` metadata record.
type Contents = (
    Vec<(String, Vec<u8>)>,
    std::collections::BTreeMap<String, String>,
);

/// The [`Contents`] of the recording at `path`.
fn contents(path: &Path) -> Contents {
    let rec = Recording::open(path).unwrap();
    let (mut messages, mut meta) = (Vec::new(), Default::default());
    rec.for_each(|item| {
        match item {
            Item::Message { topic, data, .. } => messages.push((topic.to_string(), data.to_vec())),
            Item::Metadata("case", m) => meta = m.clone(),
            _ => {}
        }
        Ok(())
    })
    .unwrap();
    (messages, meta)
}

/// End to end: a run given by built-in name and `--set` overrides of the periods and the
/// suction-free default records dt, steps, suction.a, version and commit; `undulate run` of
/// the recorded TOML writes the same messages and the same record.
#[test]
fn recorded_toml_reproduces_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first.mcap");
    undulate_ok(&[
        "run",
        "pitch-heave",
        "--set",
        "body.N=40",
        "--set",
        "time.periods=0.3",
        "--set",
        "time.steps_per_period=40",
        "--out",
        first.to_str().unwrap(),
    ]);
    let (messages, meta) = contents(&first);
    assert_eq!(meta["steps"], "12");
    assert_eq!(meta["dt"], (1.0f64 / 40.0).to_string());
    assert_eq!(meta["version"], env!("CARGO_PKG_VERSION"));
    // The commit this build was made from (build.rs sets it for the tests too): a commit of
    // this repository's history (HEAD or an ancestor: a commit may land after the build).
    let commit = &meta["commit"];
    assert_eq!(commit, env!("UNDULATE_COMMIT"));
    let git = |args: &[&str]| Command::new("git").args(args).output().ok();
    match git(&["rev-parse", "HEAD"]) {
        Some(head) if head.status.success() => {
            assert!(commit.len() == 40 && commit.chars().all(|c| c.is_ascii_hexdigit()));
            let ancestor = git(&["merge-base", "--is-ancestor", commit, "HEAD"]).unwrap();
            assert!(
                ancestor.status.success(),
                "{commit} is not in HEAD's history"
            );
        }
        _ => assert_eq!(commit, "unknown"),
    }
    let table: toml::Table = toml::from_str(&meta["toml"]).unwrap();
    let time = table["time"].as_table().unwrap();
    assert_eq!(time["dt"].as_float(), Some(1.0 / 40.0));
    assert_eq!(time["steps"].as_integer(), Some(12));
    assert_eq!(time.len(), 2, "{time:?}");
    let a = table["suction"]["a"].as_float().unwrap();
    assert_eq!(
        a,
        4.0 / std::f64::consts::PI.powi(2),
        "cosine panels' default"
    );

    let toml_file = dir.path().join("resolved.toml");
    std::fs::write(&toml_file, &meta["toml"]).unwrap();
    let again = dir.path().join("again.mcap");
    undulate_ok(&[
        "run",
        toml_file.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    let (messages2, meta2) = contents(&again);
    assert_eq!(
        messages.len(),
        12 * (4 + 3),
        "/body /wake /loads /recoil and the three /scene/* topics a step"
    );
    assert!(messages == messages2, "the re-run's messages differ");
    assert_eq!(meta, meta2);
}
