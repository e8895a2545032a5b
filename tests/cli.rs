//! The command line end to end: run, inspect, export, bad input; recordings read back with
//! the mcap crate and with Python's `mcap` package.

mod common;

use common::undulate;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};
use undulate::case::Case;
use undulate::record::reader::Recording;

fn short_wagner(out: &Path) -> Output {
    undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=0.5",
        "--out",
        out.to_str().unwrap(),
    ])
}

const TOPICS: [&str; 4] = ["/body", "/loads", "/recoil", "/wake"];

#[test]
fn run_writes_a_recording_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.mcap");
    let o = short_wagner(&out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(
        summary.contains("25 steps") && summary.contains("mean C_T"),
        "{summary}"
    );
    // The plate translates at a fixed incidence: it does no work, so no efficiency (it
    // printed "inf", thrust over the rounding of a zero power).
    assert!(
        summary.contains("no Froude efficiency (the body does no work on the fluid)")
            && !summary.contains("inf"),
        "{summary}"
    );

    // What the solver reports for the same case, in process.
    let case = Case::load("wagner", &["time.t_end=0.5".into()]).unwrap();
    let solved = undulate::sim::run_collect(&case).unwrap();

    let rec = Recording::open(&out).unwrap();
    let topics = rec.topics().unwrap();
    assert_eq!(topics.keys().cloned().collect::<Vec<_>>(), TOPICS);
    for t in topics.values() {
        assert_eq!(t.count, 25);
        assert_eq!(t.first, 20_000_000); // dt = 0.02: log time is t in ns
    }
    let fields = |topic: &str| topics[topic].fields.join(",");
    for f in [
        "s[]", "x[]", "z[]", "xc[]", "zc[]", "sc[]", "nx[]", "nz[]", "u[]", "w[]",
    ] {
        assert!(fields("/body").contains(f), "/body lacks {f}");
    }
    for f in ["x[]", "z[]", "gamma[]"] {
        assert!(fields("/wake").contains(f), "/wake lacks {f}");
    }
    for f in [
        "sc[]",
        "dp[]",
        "gamma[]",
        "lift",
        "thrust",
        "suction",
        "moment",
        "cl",
        "ct",
        "inertia_x",
        "inertia_z",
        "inertia_moment",
    ] {
        assert!(fields("/loads").contains(f), "/loads lacks {f}");
    }
    let mut cl: Vec<f64> = Vec::new();
    rec.for_each_message(|topic, _, json| {
        if topic == "/loads" {
            cl.push(json["cl"].as_f64().unwrap());
        }
        Ok(())
    })
    .unwrap();
    let expect: Vec<f64> = solved.iter().map(|r| r.loads.cl).collect();
    assert_eq!(cl, expect);
    let meta = rec.metadata().unwrap();
    // The record holds the case resolved (dt and steps explicit, the suction fraction).
    assert_eq!(
        Case::parse(&meta["case"]["toml"], &[]).unwrap(),
        case.resolved().unwrap()
    );

    // inspect and export
    let o = undulate(&["inspect", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("/loads") && text.contains("kind = \"impulsive\""));
    let o = undulate(&[
        "export",
        out.to_str().unwrap(),
        "--topic",
        "/loads",
        "--fields",
        "t,cl,ct",
        "--format",
        "csv",
    ]);
    let csv = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "t,cl,ct");
    assert_eq!(lines.len(), 26);
    let first_cl: f64 = lines[1].split(',').nth(1).unwrap().parse().unwrap();
    assert_eq!(first_cl, expect[0]);
    let o = undulate(&["export", out.to_str().unwrap(), "--fields", "dpp"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Two runs of one case write the same bytes, and the file still verifies (summary CRC). The
/// mcap writer lists the summary's schemas and channels in a per-process hash order: before
/// they were sorted, two such files differed in their last kilobyte.
#[test]
fn two_identical_runs_write_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<Vec<u8>> = ["a.mcap", "b.mcap"]
        .iter()
        .map(|name| {
            let out = dir.path().join(name);
            assert!(short_wagner(&out).status.success());
            Recording::open(&out).unwrap().topics().unwrap();
            std::fs::read(&out).unwrap()
        })
        .collect();
    let differ = files[0].iter().zip(&files[1]).position(|(a, b)| a != b);
    assert_eq!(
        (files[0].len(), differ),
        (files[1].len(), None),
        "the recordings differ (length, first differing byte)"
    );
}

/// The report of tests/python/read_mcap.py on a recording.
fn python_report(path: &Path) -> serde_json::Value {
    let o = Command::new("python3")
        .args(["tests/python/read_mcap.py", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Python's `mcap` package reads the same file: topics, counts, schemas, cl values, in the
/// default encoding (protobuf) and in JSON.
#[test]
fn python_mcap_reads_the_recording() {
    if !common::required(common::python_has("mcap"), "Python's mcap package") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = Case::load("wagner", &["time.t_end=0.5".into()]).unwrap();
    let expect: Vec<f64> = undulate::sim::run_collect(&case)
        .unwrap()
        .iter()
        .map(|r| r.loads.cl)
        .collect();
    for (flags, schema, message) in [
        (&[][..], "protobuf", "protobuf"),
        (&["--encoding", "json"][..], "jsonschema", "json"),
    ] {
        let out = dir.path().join(format!("{message}.mcap"));
        let args = ["run", "wagner", "--set", "time.t_end=0.5", "--out"];
        let o = undulate(&[&args[..], &[out.to_str().unwrap()], flags].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let report = python_report(&out);
        let counts: BTreeMap<String, u64> =
            serde_json::from_value(report["counts"].clone()).unwrap();
        assert_eq!(counts, TOPICS.iter().map(|t| (t.to_string(), 25)).collect());
        assert_eq!(report["schema_encoding"], schema);
        assert_eq!(report["message_encoding"], message);
        assert_eq!(report["compression"], "zstd");
        let cl: Vec<f64> = serde_json::from_value(report["cl"].clone()).unwrap();
        assert_eq!(cl, expect, "{message}");
    }
}

/// Python reads the viscous and beam topics of a recording with the contract's fields
/// (DESIGN.md): /drag from the step after the layer starts, /beam every step.
#[test]
fn python_reads_the_drag_and_beam_topics() {
    if !common::required(common::python_has("mcap"), "Python's mcap package") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e.mcap");
    let o = undulate(&[
        "run",
        "eel-beam",
        "--set",
        "time.periods=1.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Booleans export as 0/1.
    let o = undulate(&[
        "export",
        out.to_str().unwrap(),
        "--topic",
        "/drag",
        "--fields",
        "step,cd,backflow",
    ]);
    let csv = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && csv.starts_with("step,cd,backflow\n101,"),
        "{csv}"
    );
    assert!(
        csv.lines()
            .skip(1)
            .all(|l| l.ends_with(",0") || l.ends_with(",1"))
    );
    let report = python_report(&out);
    assert_eq!(report["counts"]["/drag"], 10);
    assert_eq!(report["counts"]["/beam"], 110);
    let contract: [(&str, &[&str]); 3] = [
        ("/drag", &["s", "upper", "lower", "total", "backflow"]),
        (
            "/beam",
            &[
                "s", "m", "f", "g", "kappa", "power", "tail_m", "tail_f", "tail_g",
            ],
        ),
        ("/recoil", &["r_x", "residual_x"]),
    ];
    for (topic, names) in contract {
        let fields: Vec<String> = serde_json::from_value(report["fields"][topic].clone()).unwrap();
        for name in names {
            assert!(
                fields.iter().any(|f| f == name),
                "{topic} lacks {name}: {fields:?}"
            );
        }
    }
}

#[test]
fn bad_input_is_one_line_exit_2_and_no_recording() {
    let dir = tempfile::tempdir().unwrap();
    let bad_file = dir.path().join("bad.toml");
    std::fs::write(
        &bad_file,
        undulate::case::builtin("wagner")
            .unwrap()
            .replace("N = 50", "N = 50\nfins = 3"),
    )
    .unwrap();
    let cases: [(&[&str], &str); 13] = [
        (
            &["eel", "--set", "recoil.streamwise=true"],
            "the full recoil needs recoil.enabled = true",
        ),
        (
            &["eel", "--set", "boundary_layer.Re=-1"],
            "boundary_layer.Re = -1",
        ),
        (
            &["eel", "--set", "boundary_layer.s0=1.5"],
            "boundary_layer.s0 = 1.5: must be in (0, 1)",
        ),
        (
            &["eel-beam", "--set", "beam.model=\"huge\""],
            "unknown variant `huge`",
        ),
        (&["wagner", "--set", "body.N=0"], "body.N = 0"),
        (&["wagner", "--set", "time.dt=0"], "time.dt = 0"),
        (&["wagner", "--set", "time.dt=-0.1"], "time.dt = -0.1"),
        (
            &["wagner", "--set", "motion.alpha=nan"],
            "motion.alpha = NaN",
        ),
        (
            &[
                "swimmer3d-tapered",
                "--set",
                "flow.span_outline=[[0.0, 0.1], [0.5, -0.02], [1.0, 0.1]]",
            ],
            "a half span l_Y in (0, 500 body.l] everywhere (it is -0.02 at s = 0.5)",
        ),
        (
            &[
                "swimmer3d-tapered",
                "--set",
                "flow.span_outline=[[0.0, 0.1], [0.8, 0.1]]",
            ],
            "points whose s cover the body, 0 to body.l",
        ),
        (
            &["swimmer3d-tapered", "--set", "flow.aspect_ratio=0.2"],
            "flow.span_outline: give the rectangle's flow.aspect_ratio or the tapered outline",
        ),
        (&[bad_file.to_str().unwrap()], "unknown field `fins`"),
        (
            &["missing-case.toml"],
            "no built-in case or file named 'missing-case.toml'",
        ),
    ];
    for (args, expect) in cases {
        let out = dir.path().join("never.mcap");
        let mut full = vec!["run"];
        full.extend_from_slice(args);
        full.extend_from_slice(&["--out", out.to_str().unwrap()]);
        let o = undulate(&full);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote a recording");
    }
}

/// A boundary layer that fails to converge stops the run with exit 1, names the step, s and
/// t, and keeps the recording up to the last good step (B = 0.6 reverses the flow).
#[test]
fn boundary_layer_failure_keeps_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fail.mcap");
    let o = undulate(&[
        "run",
        "oscillating-bl",
        "--set",
        "motion.B=0.6",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("boundary layer did not converge at s =") && err.contains("at step"),
        "{err}"
    );
    let topics = Recording::open(&out).unwrap().topics().unwrap();
    let steps = topics["/loads"].count;
    assert!(
        steps > 25 && topics["/drag"].count == steps - 25,
        "{topics:?}"
    );
}

#[test]
fn cases_lists_every_builtin() {
    let o = undulate(&["cases"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for (name, _) in undulate::case::BUILTIN {
        assert!(text.contains(name), "{name} missing from:\n{text}");
    }
}
