//! The Rerun sink end to end: .rrd files, streaming to a headless viewer, replay of MCAP, and
//! an unreachable viewer. Reads .rrd files back with Python's rerun-sdk (installed by .ci/run).
#![cfg(feature = "rerun")]

mod common;

use common::{undulate, undulate_ok};

use std::net::TcpListener;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use undulate::record::reader::Recording;

fn have_rerun_sdk() -> bool {
    common::required(common::python_has("rerun"), "Python rerun-sdk==0.36.3")
}

fn rrd_report(path: &Path) -> serde_json::Value {
    rrd_report_with(path, &[])
}

/// The report, with the columns of `entities` at their last step under "last".
fn rrd_report_with(path: &Path, entities: &[&str]) -> serde_json::Value {
    let o = Command::new("python3")
        .arg("tests/python/read_rrd.py")
        .arg(path)
        .args(entities)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

const SHORT: [&str; 4] = ["run", "wagner", "--set", "time.t_end=0.5"];
const STEPS: u64 = 25;

/// Every value of the numeric field `field` of `topic` in an MCAP recording, in order.
fn mcap_values(path: &Path, topic: &str, field: &str) -> Vec<f64> {
    let mut out = Vec::new();
    Recording::open(path)
        .unwrap()
        .for_each_message(|t, _, json| {
            if t == topic {
                out.push(json[field].as_f64().unwrap());
            }
            Ok(())
        })
        .unwrap();
    out
}

#[test]
fn rrd_holds_every_entity_once_per_step_and_the_mcap_cl() {
    if !have_rerun_sdk() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (rrd, mcap) = (dir.path().join("w.rrd"), dir.path().join("w.mcap"));
    let mut args = SHORT.to_vec();
    args.extend([
        "--rrd",
        rrd.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
    ]);
    undulate_ok(&args);
    let report = rrd_report(&rrd);
    use undulate::record::rerun_sink::entity::*;
    for path in [
        BODY,
        COLLOCATION,
        NORMALS,
        WAKE,
        PRESSURE_JUMP,
        CL,
        CT,
        RECOIL_R,
        RECOIL_THETA,
        RECOIL_RX,
    ] {
        let e = &report["entities"][format!("/{path}")];
        let steps: Vec<u64> = serde_json::from_value(e["steps"].clone())
            .unwrap_or_else(|_| panic!("no entity /{path}"));
        assert_eq!(steps, (1..=STEPS).collect::<Vec<_>>(), "/{path}");
    }
    let cl: Vec<f64> = serde_json::from_value(report["cl"].clone()).unwrap();
    assert_eq!(cl, mcap_values(&mcap, "/loads", "cl"));
}

/// The names of the views of the report's final blueprint, and the y range of the one named
/// `series` (if set).
fn views(report: &serde_json::Value) -> Vec<String> {
    report["views"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["name"].as_str().unwrap().to_string())
        .collect()
}

fn y_range(report: &serde_json::Value, view: &str) -> Option<(f64, f64)> {
    let v = report["views"]
        .as_array()?
        .iter()
        .find(|v| v["name"].as_str().is_some_and(|n| n.starts_with(view)))?;
    Some((v["range"][0].as_f64()?, v["range"][1].as_f64()?))
}

/// The plate's impulsive start: cl at step 1 is a spike (the added-mass impulse) far above
/// the rest; the final blueprint's axis of the coefficients leaves it out and holds every
/// other value. Each wake point carries its Gamma, equal to the MCAP's.
#[test]
fn rrd_axis_ignores_the_start_spike_and_wake_points_carry_gamma() {
    if !have_rerun_sdk() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (rrd, mcap) = (dir.path().join("w.rrd"), dir.path().join("w.mcap"));
    let mut args = SHORT.to_vec();
    args.extend([
        "--rrd",
        rrd.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
    ]);
    undulate_ok(&args);
    use undulate::record::rerun_sink::entity::*;
    let report = rrd_report_with(&rrd, &[&format!("/{WAKE}")]);
    let cl = mcap_values(&mcap, "/loads", "cl");
    let ct = mcap_values(&mcap, "/loads", "ct");
    let (lo, hi) = y_range(&report, "force coefficients").expect("a y range");
    let rest = || cl[1..].iter().chain(&ct[1..]);
    assert!(
        cl[0] > 2.0 * rest().fold(0.0, |m, v| f64::max(m, v.abs())),
        "{cl:?}"
    );
    assert!(hi < cl[0], "range {lo}..{hi}, spike {}", cl[0]);
    assert!(rest().all(|v| (lo..=hi).contains(v)), "range {lo}..{hi}");
    // The plate has no recoil, boundary layer or beam: no such views.
    assert_eq!(
        views(&report),
        [
            "flow: body and wake (Z up; hover a vortex for Gamma)",
            "force coefficients cl, ct (-)",
            "pressure jump dp(s) (rho U^2)",
        ]
    );
    let mut gamma: Vec<f64> = Vec::new();
    Recording::open(&mcap)
        .unwrap()
        .for_each_message(|t, _, json| {
            if t == "/wake" {
                gamma = serde_json::from_value(json["gamma"].clone()).unwrap();
            }
            Ok(())
        })
        .unwrap();
    let last = &report["last"][format!("/{WAKE}")];
    let logged: Vec<f64> = serde_json::from_value(last[GAMMA].clone())
        .unwrap_or_else(|_| panic!("no {GAMMA} on the wake: {last}"));
    assert!(!gamma.is_empty());
    assert_eq!(logged, gamma);
}

/// saithe-2d has recoil but neither a boundary layer nor a beam: recoil plots (one unit
/// each), no skin-friction, bending-moment, drag or power views.
#[test]
fn rrd_views_are_those_the_case_has() {
    if !have_rerun_sdk() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("s.rrd");
    undulate_ok(&[
        "run",
        "saithe-2d",
        "--set",
        "time.periods=0.2",
        "--rrd",
        rrd.to_str().unwrap(),
        "--no-mcap",
    ]);
    let report = rrd_report(&rrd);
    assert_eq!(
        views(&report),
        [
            "flow: body and wake (Z up; hover a vortex for Gamma)",
            "force coefficients cl, ct (-)",
            "pressure jump dp(s) (rho U^2)",
            "recoil R_X, R (l)",
            "recoil Theta (rad)",
        ]
    );
    // The distributions are bar charts over s, the time series time-series views.
    for v in report["views"].as_array().unwrap() {
        let (name, class) = (v["name"].as_str().unwrap(), v["class"].as_str().unwrap());
        let want = match name {
            n if n.starts_with("flow") => "2D",
            n if n.starts_with("pressure") => "BarChart",
            _ => "TimeSeries",
        };
        assert_eq!(class, want, "{name}");
    }
}

/// A 3D case (`heave-ar8`) adds a 3D view of its vortex-ring lattice: the body's panels at
/// every step and the wake's rings on the wake's schedule (every 5th step), each ring a
/// closed line strip carrying its Gamma, the MCAP's ring strengths; its 2D flow view stays.
/// The 2D cases of the other tests have no such view.
#[test]
fn rrd_shows_the_lattice_and_its_wake_in_3d() {
    if !have_rerun_sdk() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (rrd, mcap) = (dir.path().join("h.rrd"), dir.path().join("h.mcap"));
    undulate_ok(&[
        "run",
        "heave-ar8",
        "--set",
        "time.periods=0.44",
        "--rrd",
        rrd.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
    ]);
    use undulate::record::rerun_sink::entity::*;
    let (body, wake) = (format!("/{LATTICE_BODY}"), format!("/{LATTICE_WAKE}"));
    let report = rrd_report_with(&rrd, &[&body, &wake]);
    let steps = |path: &str| -> Vec<u64> {
        serde_json::from_value(report["entities"][path]["steps"].clone())
            .unwrap_or_else(|_| panic!("no entity {path}"))
    };
    assert_eq!(steps(&body), (1..=11).collect::<Vec<_>>());
    assert_eq!(steps(&wake), [1, 6, 11]);
    assert_eq!(steps(&format!("/{WAKE}")), [1, 6, 11]);
    let mut last = std::collections::BTreeMap::new();
    Recording::open(&mcap)
        .unwrap()
        .for_each_message(|t, _, json| {
            last.insert(t.to_string(), json);
            Ok(())
        })
        .unwrap();
    for (path, topic, field, rings) in [
        (&body, "/loads", "ring_gamma", 64),
        (&wake, "/wake", "gamma", 10 * 8),
    ] {
        let logged = &report["last"][path];
        let gamma: Vec<f64> = serde_json::from_value(last[topic][field].clone()).unwrap();
        assert_eq!(gamma.len(), rings, "{path}");
        assert_eq!(logged[GAMMA], serde_json::json!(gamma), "{path}");
        let strips = logged["LineStrips3D:strips"].as_array().unwrap();
        assert_eq!(strips.len(), rings, "{path}");
    }
    let names = views(&report);
    let lattice = report["views"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["name"].as_str().unwrap().starts_with("lattice"))
        .unwrap_or_else(|| panic!("no lattice view: {names:?}"));
    assert_eq!(lattice["class"], "3D");
    assert!(names.iter().any(|n| n.starts_with("flow: body and wake")));
}

/// A run with a boundary layer adds the skin-friction views from the step after the layer
/// starts (t = T, step 100 of the eel), and the drag coefficient equals the MCAP's.
#[test]
fn rrd_shows_the_skin_friction_once_the_layer_starts() {
    if !have_rerun_sdk() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (rrd, mcap) = (dir.path().join("e.rrd"), dir.path().join("e.mcap"));
    undulate_ok(&[
        "run",
        "eel",
        "--set",
        "time.periods=1.1",
        "--set",
        "time.steps_per_period=100",
        "--rrd",
        rrd.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
    ]);
    let report = rrd_report(&rrd);
    use undulate::record::rerun_sink::entity::*;
    for path in [FRICTION_UPPER, FRICTION_LOWER, CD] {
        let steps: Vec<u64> =
            serde_json::from_value(report["entities"][format!("/{path}")]["steps"].clone())
                .unwrap_or_else(|_| panic!("no entity /{path}"));
        assert_eq!(steps, (101..=110).collect::<Vec<_>>(), "/{path}");
    }
    // Without a beam in the case there is no bending-moment entity nor view; the skin
    // friction of each side has a bar chart, cd a plot of its own.
    assert!(
        report["entities"]
            .get(format!("/{BENDING_MOMENT}"))
            .is_none()
    );
    let names = views(&report);
    assert!(!names.iter().any(|n| n.contains("bending")), "{names:?}");
    for view in [
        "skin friction E sqrt(s/l), upper side (-)",
        "skin friction E sqrt(s/l), lower side (-)",
        "drag coefficient cd (-)",
    ] {
        assert!(names.iter().any(|n| n == view), "{view}: {names:?}");
    }
    let cd = mcap_values(&mcap, "/drag", "cd");
    let rrd_cd: Vec<f64> = serde_json::from_value(report["cd"].clone()).unwrap();
    assert_eq!(rrd_cd, cd);
}

/// A case with a beam adds the bending moment (a bar chart over s) and the mechanical power
/// at every step.
#[test]
fn rrd_shows_the_bending_moment_of_a_beam_case() {
    if !have_rerun_sdk() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("b.rrd");
    undulate_ok(&[
        "run",
        "beam-small",
        "--set",
        "time.periods=0.3",
        "--rrd",
        rrd.to_str().unwrap(),
        "--no-mcap",
    ]);
    let report = rrd_report(&rrd);
    use undulate::record::rerun_sink::entity::*;
    for path in [BENDING_MOMENT, POWER] {
        let steps: Vec<u64> =
            serde_json::from_value(report["entities"][format!("/{path}")]["steps"].clone())
                .unwrap_or_else(|_| panic!("no entity /{path}"));
        assert_eq!(steps, (1..=30).collect::<Vec<_>>(), "/{path}");
    }
    let names = views(&report);
    for view in [
        "bending moment M(s) (rho U^2 l^2)",
        "mechanical power (rho U^3 l)",
    ] {
        assert!(names.iter().any(|n| n == view), "{view}: {names:?}");
    }
}

#[test]
fn replay_of_the_mcap_equals_the_live_rrd() {
    if !have_rerun_sdk() {
        return;
    }
    // The plate (10 entities), and the eel with drag and beam (15: /drag and /beam replay).
    let eel = ["run", "eel-beam", "--set", "time.periods=1.2"];
    for (run, entities) in [(&SHORT[..], 10), (&eel[..], 15)] {
        let dir = tempfile::tempdir().unwrap();
        let (live, mcap, replayed) = (
            dir.path().join("live.rrd"),
            dir.path().join("w.mcap"),
            dir.path().join("replay.rrd"),
        );
        let mut args = run.to_vec();
        args.extend([
            "--rrd",
            live.to_str().unwrap(),
            "--out",
            mcap.to_str().unwrap(),
        ]);
        undulate_ok(&args);
        undulate_ok(&[
            "replay",
            mcap.to_str().unwrap(),
            "--rrd",
            replayed.to_str().unwrap(),
        ]);
        let (a, b) = (rrd_report(&live), rrd_report(&replayed));
        assert_eq!(a["digest"].as_object().unwrap().len(), entities, "{run:?}");
        assert_eq!(a["digest"], b["digest"], "{run:?}");
    }
}

/// The viewer binary that rerun-sdk ships (the `rerun` on PATH is a Python launcher that
/// runs it as a child, which a signal to the launcher would leave running).
fn viewer_binary() -> Option<String> {
    let o = Command::new("python3")
        .args([
            "-c",
            "import os, rerun_cli; print(os.path.join(os.path.dirname(rerun_cli.__file__), 'rerun'))",
        ])
        .output()
        .ok()?;
    let path = String::from_utf8(o.stdout).ok()?.trim().to_string();
    let found = o.status.success() && Path::new(&path).exists();
    common::required(found, "the rerun viewer (rerun-sdk)").then_some(path)
}

/// Starts `rerun --save OUT --port P` headless and waits until it listens.
fn headless_viewer(binary: &str, out: &Path, port: u16) -> std::process::Child {
    let mut child = Command::new(binary)
        .args(["--save", out.to_str().unwrap(), "--port", &port.to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        if Instant::now() > deadline {
            child.kill().ok();
            panic!("rerun did not start listening");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    child
}

/// Sends `signal` to the viewer and waits for it.
fn stop_viewer(mut viewer: std::process::Child, signal: &str) {
    Command::new("kill")
        .args([signal, &viewer.id().to_string()])
        .status()
        .unwrap();
    viewer.wait().unwrap();
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn streams_to_a_headless_viewer() {
    let Some(binary) = viewer_binary().filter(|_| have_rerun_sdk()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (saved, direct) = (dir.path().join("saved.rrd"), dir.path().join("direct.rrd"));
    let port = free_port();
    let viewer = headless_viewer(&binary, &saved, port);
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let mut args = SHORT.to_vec();
    args.extend([
        "--no-mcap",
        "--rerun-connect",
        &url,
        "--rrd",
        direct.to_str().unwrap(),
    ]);
    undulate_ok(&args);
    // The viewer writes as it receives; give it a moment, then stop it as Ctrl-C would.
    std::thread::sleep(Duration::from_secs(1));
    stop_viewer(viewer, "-INT");
    assert_eq!(rrd_report(&saved)["digest"], rrd_report(&direct)["digest"]);
}

#[test]
fn unreachable_viewer_warns_and_the_run_completes() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("w.mcap");
    let url = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let mut args = SHORT.to_vec();
    args.extend(["--rerun-connect", &url, "--out", mcap.to_str().unwrap()]);
    let o = undulate(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.matches("warning").count(), 1, "{err}");
    assert!(err.contains("no Rerun viewer is listening"), "{err}");
    assert_eq!(mcap_values(&mcap, "/loads", "cl").len() as u64, STEPS);
}

/// A viewer killed mid-run: the run completes, says so once, and the MCAP is complete.
#[test]
fn viewer_closed_mid_run_does_not_stop_the_run() {
    let Some(binary) = viewer_binary() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("c.mcap");
    let port = free_port();
    let viewer = headless_viewer(&binary, &dir.path().join("v.rrd"), port);
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let run = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args([
            "run",
            "chopra-large",
            "--rerun-connect",
            &url,
            "--out",
            mcap.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    stop_viewer(viewer, "-KILL");
    let o = run.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.lines().filter(|l| l.contains("warning")).count() <= 1,
        "{err}"
    );
    assert_eq!(mcap_values(&mcap, "/loads", "cl").len(), 1200);
}
