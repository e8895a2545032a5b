//! Writers that never destroy and signals that end a run cleanly (issue 14, first part): each
//! test reproduces a defect of the earlier code.

mod common;

use common::undulate;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use undulate::record::reader::Recording;

fn loads_count(path: &Path) -> u64 {
    Recording::open(path).unwrap().topics().unwrap()["/loads"].count
}

/// SIGTERM and SIGHUP end a run as Ctrl-C does: exit 130 and a readable recording of the
/// steps done (the earlier code left an unreadable file).
#[test]
fn sigterm_and_sighup_close_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    for signal in ["TERM", "HUP"] {
        let out = dir.path().join(format!("{signal}.mcap"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
            .args(["run", "wagner", "--set", "time.t_end=1000", "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1500));
        send(&child, signal);
        let (status, _) = exit_within(&mut child, Duration::from_secs(30));
        assert_eq!(status.code(), Some(130), "SIG{signal}");
        let n = loads_count(&out);
        println!("SIG{signal}: recording of {n} steps kept");
        assert!(n > 0);
    }
}

/// A run whose .rrd cannot be created leaves an existing recording at --out untouched (the
/// earlier code turned a 3.3 MB recording into a 20 kB stub).
#[test]
fn a_failed_run_leaves_an_existing_recording_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.mcap");
    let out_s = out.to_str().unwrap();
    assert!(
        undulate(&["run", "wagner", "--set", "time.t_end=1", "--out", out_s])
            .status
            .success()
    );
    let before = std::fs::read(&out).unwrap();
    let o = undulate(&[
        "run",
        "wagner",
        "--out",
        out_s,
        "--rrd",
        "/nonexistent/dir/x.rrd",
    ]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(&out).unwrap(), before);
}

/// Two runs on one --out: one wins whole, the file reads back complete (the earlier code left
/// an unreadable file and both exited 0).
#[test]
fn two_runs_on_one_path_leave_one_whole_recording() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("both.mcap");
    let spawn = || {
        Command::new(env!("CARGO_BIN_EXE_undulate"))
            .args(["run", "wagner", "--set", "time.t_end=4", "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap()
    };
    let (mut a, mut b) = (spawn(), spawn());
    assert!(a.wait().unwrap().success() && b.wait().unwrap().success());
    assert_eq!(loads_count(&out), 200);
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "temporary files left behind: {left:?}");
}

/// No output may be one of the inputs: `run c.toml --out c.toml` and
/// `replay x.mcap --rrd x.mcap` refuse with exit 2 and leave the file as it was (the earlier
/// code overwrote the case file and destroyed the recording).
#[test]
fn outputs_never_overwrite_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("c.toml");
    std::fs::write(&case, undulate::case::builtin("wagner").unwrap()).unwrap();
    let case_s = case.to_str().unwrap();
    let text = std::fs::read(&case).unwrap();
    let o = undulate(&["run", case_s, "--out", case_s]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("--out"));
    assert_eq!(std::fs::read(&case).unwrap(), text);

    let rec = dir.path().join("x.mcap");
    let rec_s = rec.to_str().unwrap();
    assert!(
        undulate(&["run", "wagner", "--set", "time.t_end=0.5", "--out", rec_s])
            .status
            .success()
    );
    let bytes = std::fs::read(&rec).unwrap();
    let o = undulate(&["replay", rec_s, "--rrd", rec_s]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(std::fs::read(&rec).unwrap(), bytes);
    let o = undulate(&["run", "wagner", "--out", rec_s, "--rrd", rec_s]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&rec).unwrap(), bytes);
}

/// A long run reserves nothing in proportion to its step count (50 million steps reserved
/// 6.3 GB of address space up front for the run summary).
#[test]
fn a_long_run_reserves_no_memory_up_front() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(["run", "wagner", "--set", "time.steps=50000000", "--no-mcap"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmSize:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap();
    println!(
        "address space of a 5e7-step run after 1.5 s: {:.0} MB",
        kb as f64 / 1e3
    );
    assert!(kb < 3_000_000, "{kb} kB");
}

/// `--out /dev/full`: exit 1 with "No space left on device" (the earlier writer panicked,
/// "self.writer should never be None", exit 101), and the device is still a device (the
/// temporary-file writer renamed a regular file over /dev/full). /dev/null takes a run.
#[test]
fn a_full_device_stops_the_run_cleanly() {
    use std::os::unix::fs::FileTypeExt;
    let o = undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=1",
        "--out",
        "/dev/full",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for dev in ["/dev/full", "/dev/null"] {
        let kind = std::fs::metadata(dev).unwrap().file_type();
        assert!(kind.is_char_device(), "{dev} is no longer a device");
    }
    let o = undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=1",
        "--out",
        "/dev/null",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
}

/// `--out` a symbolic link: the file it points to gets the recording, the link stays.
#[test]
fn a_link_as_out_keeps_the_link() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("real.mcap");
    let link = dir.path().join("link.mcap");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=0.5",
        "--out",
        link.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(loads_count(&target), 25);
}

/// A tmpfs of 2 MB mounted for the test (root only), unmounted on drop.
struct SmallDisk(tempfile::TempDir);

impl SmallDisk {
    fn mount() -> Option<SmallDisk> {
        let dir = tempfile::tempdir().ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=2m", "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(SmallDisk(dir))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.0.path()).status();
    }
}

/// A disk that fills in the middle of a run: exit 1, "No space left on device", and the
/// recording of the steps written so far kept readable at --out (the earlier writer said
/// "recording so far kept" about a file without an index that no reader opened). Needs
/// root for the small tmpfs; skipped otherwise.
#[test]
fn a_disk_that_fills_keeps_a_readable_recording() {
    let Some(disk) = SmallDisk::mount() else {
        eprintln!("SKIPPED: cannot mount a small tmpfs (needs root)");
        return;
    };
    let out = disk.0.path().join("full.mcap");
    let o = undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=100",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{err}");
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("No space left on device") && err.contains("kept in"),
        "{err}"
    );
    let n = loads_count(&out);
    println!("a 2 MB disk kept {n} steps");
    assert!(n > 100, "{n}");
    let left: Vec<_> = std::fs::read_dir(disk.0.path())
        .unwrap()
        .flatten()
        .collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

/// Physically impossible inputs stop before the run with exit 2 and one line naming the
/// field (saithe-2d with A = 0.15 "diverged at step 1"; dt = 1e-300 ran with exit 0).
#[test]
fn impossible_inputs_are_case_errors() {
    for (case, set, field) in [
        ("saithe-2d", "motion.A=0.15", "motion.A = 0.15"),
        ("wagner", "time.dt=1e-300", "time.dt = 1e-300"),
        ("pitch-heave", "motion.omega=1e12", "motion.omega = 1e12"),
        (
            "eel",
            "boundary_layer.Re=1e-300",
            "boundary_layer.Re = 1e-300",
        ),
        ("anguilliform-recoil", "body.M_b=1e300", "body.M_b = 1e300"),
        ("wagner", "motion.U=[1.0]", "motion.U = [1.0]"),
    ] {
        let o = undulate(&["run", case, "--set", set, "--no-mcap"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{case} {set}: {err}");
        assert!(err.contains(field), "{case} {set}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// A run that needs over 2 GB says so before it starts (body.N = 20000 took 6.3 GB and no
/// step in 100 s without a word).
#[test]
fn a_huge_run_says_what_it_needs_first() {
    use std::io::{BufRead, BufReader};
    let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(["run", "wagner", "--set", "body.N=20000", "--no-mcap"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    println!("{line}");
    assert!(
        line.starts_with("warning: this run needs about 6.4 GB"),
        "{line}"
    );
}

/// Sends SIG`signal` (TERM, HUP) to `child`.
fn send(child: &std::process::Child, signal: &str) {
    let sent = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
}

/// Waits for `child` at most `limit`; its exit status and the time it took.
fn exit_within(
    child: &mut std::process::Child,
    limit: Duration,
) -> (std::process::ExitStatus, f64) {
    let started = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return (s, started.elapsed().as_secs_f64());
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            panic!("still running {limit:?} after being asked to stop");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A stop request is honoured within a second even in the middle of a step that would take
/// ten minutes (the earlier code waited for the step: a SIGTERM to a `body.N = 20000` run sat
/// out its 168 s step): exit 130, and every step finished before it is in the recording.
#[test]
fn a_stop_request_does_not_wait_for_a_long_step() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stalled.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(["run", "wagner", "--out"])
        .arg(&out)
        .env("UNDULATE_TEST_STALL_AT_STEP", "40")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // 39 steps of wagner take well under a second; then step 40 stalls.
    std::thread::sleep(Duration::from_millis(2500));
    assert!(child.try_wait().unwrap().is_none(), "the run ended early");
    send(&child, "TERM");
    let (status, took) = exit_within(&mut child, Duration::from_secs(30));
    println!("SIGTERM inside a stalled step: exit {status} after {took:.3} s");
    assert_eq!(status.code(), Some(130));
    assert!(took < 1.0, "the stop took {took:.3} s");
    assert_eq!(loads_count(&out), 39, "every finished step is recorded");
}

/// A viewer that accepts the connection and never answers costs a warning, not the run: the
/// run ends, its MCAP whole (the earlier code never exited, stuck in the Rerun SDK's
/// shutdown).
#[cfg(feature = "rerun")]
#[test]
fn a_silent_viewer_cannot_hold_the_run() {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    // Accept every connection and never read or write.
    std::thread::spawn(move || {
        let held: Vec<_> = listener.incoming().collect();
        drop(held);
    });
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("silent.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_undulate"))
        .args(["run", "pitch-heave", "--set", "time.steps=800", "--out"])
        .arg(&out)
        .args([
            "--rerun-connect",
            &format!("rerun+http://127.0.0.1:{port}/proxy"),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (status, took) = exit_within(&mut child, Duration::from_secs(120));
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    println!("silent viewer: exit {status} after {took:.1} s; stderr:\n{err}");
    assert!(status.success());
    assert!(err.contains("warning"), "{err}");
    assert_eq!(loads_count(&out), 800);
}
