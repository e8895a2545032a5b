//! The runner and its flow models (issue 10): every built-in case reproduces the messages of
//! the code before the split, trials are pure, the elongated-body model runs the same
//! pipeline, output schedules thin the topics, checkpoints resume bit-identically, and no
//! non-finite number reaches a recording.

mod common;

use common::undulate;

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use undulate::case::{BUILTIN, Case};
use undulate::record::reader::{Item, Recording};
use undulate::record::topics::TOPICS;
use undulate::sim::Simulation;

/// Per topic: message count and the SHA-256 (first 16 hex digits) of every message's JSON
/// bytes in step order, as tests/golden/builtin-digests.json holds them.
type Digests = BTreeMap<String, (u64, String)>;

const GOLDEN: &str = "tests/golden/builtin-digests.json";

fn golden() -> BTreeMap<String, Digests> {
    serde_json::from_str(include_str!("golden/builtin-digests.json")).unwrap()
}

fn digests_of_run(case: &Case) -> Digests {
    let mut sim = Simulation::new(case).unwrap();
    let mut hashers: BTreeMap<&str, (u64, Sha256)> = BTreeMap::new();
    for _ in 0..sim.steps {
        let rec = sim.advance().unwrap();
        for t in &TOPICS {
            if let Some(data) = rec.json(t.id) {
                let (n, h) = hashers.entry(t.topic).or_insert((0, Sha256::new()));
                *n += 1;
                h.update(data.unwrap());
            }
        }
    }
    hashers
        .into_iter()
        .map(|(t, (n, h))| {
            (
                t.to_string(),
                (n, format!("{:x}", h.finalize())[..16].to_string()),
            )
        })
        .collect()
}

/// Every built-in case of the golden file gives, topic by topic, the same bytes as when the
/// digests were taken: first from the code before the flow-model split (issue 10), retaken
/// when issue 16 changed the panel method's force evaluation and shedding on purpose.
#[test]
fn builtin_cases_reproduce_the_recorded_digests() {
    let golden = golden();
    let mut checked = 0;
    for (name, _) in BUILTIN {
        let Some(expect) = golden.get(*name) else {
            continue;
        };
        let case = Case::load(name, &[]).unwrap();
        let got = digests_of_run(&case);
        assert_eq!(
            &got, expect,
            "{name}: messages differ from the golden digests"
        );
        checked += 1;
    }
    assert_eq!(checked, golden.len(), "a golden case is no longer built in");
}

/// Retakes the golden digests of the same cases from this code, after a change meant to
/// change recorded numbers (say so in the commit): `cargo test --release --features hdf5
/// --test architecture -- --ignored retake_golden_digests`.
#[test]
#[ignore = "writes tests/golden/builtin-digests.json; run by hand after an intended change"]
fn retake_golden_digests() {
    let retaken: BTreeMap<String, Digests> = golden()
        .into_keys()
        .map(|name| {
            let case = Case::load(&name, &[]).unwrap();
            let digests = digests_of_run(&case);
            (name, digests)
        })
        .collect();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(GOLDEN);
    std::fs::write(path, serde_json::to_string_pretty(&retaken).unwrap() + "\n").unwrap();
}

/// A trial changes nothing: two evaluations give identical loads, and the model's whole
/// state is the same after any number of them (panels with roll-up and recoil; the
/// elongated-body model with the full recoil and the boundary layer).
#[test]
fn trials_are_pure() {
    for (name, steps) in [("anguilliform-recoil", 20), ("eel-ebt", 220)] {
        let case = Case::load(name, &[]).unwrap();
        let mut sim = Simulation::new(&case).unwrap();
        for _ in 0..steps {
            sim.advance().unwrap();
        }
        let before = sim.model_state();
        let a = sim.trial_loads().unwrap();
        for _ in 0..3 {
            sim.trial_loads().unwrap();
        }
        let b = sim.trial_loads().unwrap();
        assert_eq!(a, b, "{name}: two trials differ");
        assert_eq!(
            sim.model_state(),
            before,
            "{name}: a trial changed the model"
        );
        assert!(!before.is_empty());
    }
}

/// Lighthill's (1960) small-amplitude mean thrust, eq 1.6, from the large-amplitude model.
#[test]
fn elongated_body_gives_lighthill_1960_thrust() {
    let a = undulate::validate::elongated_body::lighthill_1960();
    println!(
        "mean thrust {:.9e} against eq 1.6 {:.9e}: relative error {:.2e}",
        a.computed, a.reference, a.error
    );
    assert!(a.passed(), "{a:?}");
}

/// The recoil, the full recoil with drag and the beam close on the elongated-body loads.
#[test]
fn elongated_body_recoil_and_beam_close() {
    for a in undulate::validate::elongated_body::recoil_and_beam(4.0) {
        println!("{}: {:.2e}", a.name, a.error);
        assert!(a.passed(), "{a:?}");
    }
}

/// Messages per topic and file size of a recording.
fn counts(path: &Path) -> BTreeMap<String, u64> {
    let rec = Recording::open(path).unwrap();
    rec.topics()
        .unwrap()
        .into_iter()
        .map(|(t, s)| (t, s.count))
        .collect()
}

/// `output.wake_every = 10` writes a tenth of the /wake messages and everything else every
/// step; the recording shrinks.
#[test]
fn output_schedule_thins_one_topic() {
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &Path, extra: &[&str]| {
        let mut args = vec!["run", "wagner", "--set", "time.t_end=4", "--out"];
        args.push(out.to_str().unwrap());
        args.extend(extra);
        let o = undulate(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let (all, thin) = (dir.path().join("all.mcap"), dir.path().join("thin.mcap"));
    let once = dir.path().join("once.mcap");
    run(&all, &[]);
    run(&thin, &["--set", "output.wake_every=10"]);
    run(&once, &["--set", "output.wake_every=1000"]);
    let (a, b) = (counts(&all), counts(&thin));
    assert_eq!(a["/wake"], 200);
    assert_eq!(b["/wake"], 20);
    assert_eq!(counts(&once)["/wake"], 1);
    for t in ["/body", "/loads", "/recoil"] {
        assert_eq!(a[t], 200);
        assert_eq!(b[t], 200);
    }
    // The wake's share of the file is what a run that writes it once saves; a tenth of it
    // stays with wake_every = 10.
    let size = |p: &Path| std::fs::metadata(p).unwrap().len() as f64;
    let (all, thin, once) = (size(&all), size(&thin), size(&once));
    println!("wagner 200 steps: {all} bytes; wake_every = 10: {thin}; wake once: {once}");
    let kept = (thin - once) / (all - once);
    println!("wake_every = 10 keeps {kept:.3} of the wake's bytes");
    assert!((0.05..0.15).contains(&kept), "{kept}");
    let o = undulate(&["run", "wagner", "--set", "output.wake_every=0", "--no-mcap"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("output.wake_every"));
}

/// Every message of the data topics (JSON; not the Foxglove scene's) of a recording from
/// `from_step` on: topic and bytes, in file order.
fn messages_from(path: &Path, from_step: u64) -> Vec<(String, Vec<u8>)> {
    let rec = Recording::open(path).unwrap();
    let mut out = Vec::new();
    rec.for_each(|item| {
        if let Item::Message {
            topic,
            data,
            json: true,
            ..
        } = item
        {
            let v: serde_json::Value = serde_json::from_slice(data)?;
            if v["step"].as_u64().unwrap() >= from_step {
                out.push((topic.to_string(), data.to_vec()));
            }
        }
        Ok(())
    })
    .unwrap();
    out
}

/// The message encodings of a recording's data channels.
fn data_encodings(path: &Path) -> Vec<String> {
    let mut out = Vec::new();
    Recording::open(path)
        .unwrap()
        .for_each(|item| {
            if let Item::Channel(c) = item
                && TOPICS.iter().any(|t| t.topic == c.topic)
            {
                out.push(c.message_encoding.clone());
            }
            Ok(())
        })
        .unwrap();
    out
}

/// A resumed run records in the encoding of the run it continues (it fell back to the
/// default, protobuf, when `resume` was not given `--encoding` again); `--encoding` on
/// `resume` still chooses.
#[test]
fn resume_keeps_the_runs_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first.mcap");
    let path = |p: &Path| p.to_str().unwrap().to_string();
    let o = undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=0.5",
        "--encoding",
        "json",
        "--checkpoint-every",
        "10",
        "--out",
        &path(&first),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let checkpoint = path(&first.with_extension("checkpoint"));
    for (given, expected) in [(None, "json"), (Some("protobuf"), "protobuf")] {
        let out = dir.path().join(format!("resumed-{expected}.mcap"));
        let mut args = vec!["resume".to_string(), checkpoint.clone(), "--out".into()];
        args.push(path(&out));
        if let Some(e) = given {
            args.extend(["--encoding".to_string(), e.to_string()]);
        }
        let o = undulate(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let encodings = data_encodings(&out);
        assert!(!encodings.is_empty());
        assert!(
            encodings.iter().all(|e| e == expected),
            "--encoding {given:?}: {encodings:?}"
        );
    }
}

/// A run killed with SIGKILL and resumed from its last checkpoint writes, from that step on,
/// the same bytes as a run that was never interrupted (roll-up, full recoil, boundary layer).
#[test]
fn killed_run_resumes_bit_identically() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, killed) = (
        dir.path().join("whole.mcap"),
        dir.path().join("killed.mcap"),
    );
    let case = ["eel-recoil", "--set", "time.periods=3"];
    let o = undulate(&[&["run"], &case[..], &["--out", whole.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let checkpoint = killed.with_extension("checkpoint");
    let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(
            [
                &["run"],
                &case[..],
                &[
                    "--out",
                    killed.to_str().unwrap(),
                    "--checkpoint-every",
                    "25",
                ],
            ]
            .concat(),
        )
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once a checkpoint past the recoil's start (t_r = 2T, step 200) exists.
    let started = Instant::now();
    let step_of = |p: &Path| -> Option<u64> {
        let cp: serde_json::Value = serde_json::from_slice(&std::fs::read(p).ok()?).ok()?;
        cp["step"].as_u64()
    };
    while step_of(&checkpoint).is_none_or(|s| s < 225) {
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no checkpoint"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let step = step_of(&checkpoint).unwrap();
    assert!(step < 300, "the run finished before the kill");

    let resumed = dir.path().join("resumed.mcap");
    let o = undulate(&[
        "resume",
        checkpoint.to_str().unwrap(),
        "--out",
        resumed.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (
        messages_from(&whole, step + 1),
        messages_from(&resumed, step + 1),
    );
    println!("resumed from step {step}: {} messages compared", b.len());
    assert_eq!(b.len(), a.len());
    assert!(
        a == b,
        "the resumed run's messages differ from the uninterrupted run's"
    );
    assert!(
        messages_from(&resumed, 0).len() == b.len(),
        "the resumed recording starts later"
    );
}

/// A NaN in a recorded quantity stops the run with exit 1, names it, and never reaches the
/// file (serde_json would write it as null).
#[test]
fn a_nan_stops_the_run_and_is_never_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nan.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args([
            "run",
            "wagner",
            "--set",
            "time.t_end=0.2",
            "--out",
            out.to_str().unwrap(),
        ])
        .env("UNDULATE_TEST_NAN_AT_STEP", "5")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("step 5") && err.contains("/loads.ct"), "{err}");
    let all = messages_from(&out, 0);
    assert_eq!(counts(&out)["/loads"], 4);
    assert!(
        all.iter()
            .all(|(_, d)| !String::from_utf8_lossy(d).contains("null"))
    );
}

/// The elongated-body recording reads back in Python with the panels' topics and fields.
#[test]
fn elongated_body_recording_reads_back() {
    if !common::required(common::python_has("mcap"), "Python's mcap package") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ebt.mcap");
    let o = undulate(&[
        "run",
        "eel-ebt",
        "--set",
        "time.periods=2.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new("python3")
        .args(["tests/python/read_mcap.py", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for t in ["/body", "/wake", "/loads", "/recoil", "/beam"] {
        assert_eq!(report["counts"][t], 250, "{t}");
    }
    assert_eq!(report["counts"]["/drag"], 150);
    let rec = Recording::open(&out).unwrap();
    let meta = rec.metadata().unwrap();
    let case = Case::parse(&meta["case"]["toml"], &[]).unwrap();
    assert_eq!(case.flow.model, undulate::case::FlowKind::ElongatedBody);
}

/// The momentum check of the loads: on the heaving plate the mean thrust from the rate of
/// change of the fluid impulse of all vorticity (recorded as `/loads.thrust_impulse`) agrees
/// with the pressure-jump and suction thrust over the last period, and so do the lift
/// histories.
#[test]
fn impulse_thrust_agrees_with_pressure_thrust_on_a_heaving_plate() {
    let case = Case::load("heave-garrick", &[]).unwrap();
    let (dt, _) = case.timing().unwrap();
    let per = (case.midline().period().unwrap() / dt).round() as usize;
    let recs = undulate::sim::run_collect(&case).unwrap();
    let last = &recs[recs.len() - per..];
    let mean =
        |f: fn(&undulate::record::StepRecord) -> f64| last.iter().map(f).sum::<f64>() / per as f64;
    let (pressure, impulse) = (mean(|r| r.loads.thrust), mean(|r| r.loads.thrust_impulse));
    let err = (impulse - pressure).abs() / pressure.abs();
    let rms = |f: fn(&undulate::record::StepRecord) -> f64| {
        (last.iter().map(|r| f(r).powi(2)).sum::<f64>() / per as f64).sqrt()
    };
    let lift_err = rms(|r| r.loads.lift - r.loads.lift_impulse) / rms(|r| r.loads.lift);
    println!(
        "heave-garrick mean thrust: pressure {pressure:.6e}, impulse {impulse:.6e} ({err:.2e}); lift rms difference {lift_err:.2e}"
    );
    assert!(err < 0.01, "{err}");
    assert!(lift_err < 0.01, "{lift_err}");
}
