//! Helpers shared by the integration tests.

// Each test crate uses only some of them.
#![allow(dead_code)]

use std::process::{Command, Output, Stdio};

/// Whether a test's outside requirement `what` is met. Outside CI a missing one skips the
/// test with a message; in CI (which installs everything, .ci/run) it fails the test.
pub fn required(available: bool, what: &str) -> bool {
    required_as(
        available,
        what,
        "pip install -r tests/python/requirements.txt",
    )
}

/// [`required`], with how to install `what` in the message.
pub fn required_as(available: bool, what: &str, install: &str) -> bool {
    if !available {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install {what} (.ci/run)"
        );
        eprintln!("SKIPPED: {what} is not installed ({install})");
    }
    available
}

/// Whether Python can import `module`.
pub fn python_has(module: &str) -> bool {
    Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Runs the undulate binary with `args` to the end.
pub fn undulate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs the undulate binary with `args`, failing the test with its stderr unless it succeeds.
pub fn undulate_ok(args: &[&str]) -> Output {
    let o = undulate(args);
    assert!(
        o.status.success(),
        "undulate {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Steps enough to reach every switch-on (recoil, boundary layer) of `case` and `past` more
/// (at least `past`), at most the case's own.
pub fn steps_past_switch_ons(case: &undulate::case::Case, past: u64) -> u64 {
    let (dt, steps) = case.timing().unwrap();
    let starts = [case.recoil_start(), case.boundary_layer_start()];
    let last = starts.into_iter().flatten().fold(0.0, f64::max);
    ((last / dt).ceil() as u64 + past).max(past).min(steps)
}
