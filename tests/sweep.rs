//! Parameter sweeps end to end: a 12-run sweep over frequency and amplitude run here
//! (`--jobs 2`) and through Slurm (`sbatch`, tools/slurm-local.sh) gives the same table;
//! a killed or failed run, and only it, is rerun by `--resume`; the summary read back from a
//! recording equals the one computed as the run went.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::SystemTime;

/// The sweep: the eel swimming freely (`eel-free`), short runs (8 periods of 40 steps, 40
/// panels) with the beam, 4 amplitudes x 3 frequencies, each frequency starting near the
/// speed it reaches; its 12 runs take ~70 s on 2 cores. The file the README's figure comes
/// from.
const SWEEP: &str = include_str!("../docs/sweep-eel.toml");

fn undulate(args: &[&str]) -> Output {
    let out = common::undulate(args);
    eprintln!(
        "undulate {}:\n{}{}",
        args.join(" "),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Writes the test sweep file into `dir`.
fn sweep_file(dir: &Path) -> PathBuf {
    let file = dir.join("eel.toml");
    std::fs::write(&file, SWEEP).unwrap();
    file
}

/// The sweep run here once (shared by the tests of this file): its directory.
fn local_sweep() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let file = sweep_file(tmp.path());
        let dir = tmp.path().join("local");
        let d = dir.to_str().unwrap();
        let out = undulate(&["sweep", file.to_str().unwrap(), "--dir", d, "--jobs", "2"]);
        assert!(out.status.success());
        assert!(undulate(&["sweep", "collect", d]).status.success());
        (tmp, dir)
    })
    .1
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The table's rows as maps of column to cell.
fn rows(csv: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            head.iter()
                .map(|h| h.to_string())
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// Modification times of every recording of a sweep.
fn stamps(dir: &Path) -> Vec<(String, SystemTime)> {
    let mut v: Vec<_> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .map(|p| {
            let t = std::fs::metadata(&p).unwrap().modified().unwrap();
            (p.file_name().unwrap().to_string_lossy().into_owned(), t)
        })
        .collect();
    v.sort();
    v
}

/// Every recording of `after` is the one of `before` (same modification time), but for the
/// runs `rerun`, which were written again.
fn unchanged_but(before: &[(String, SystemTime)], after: &[(String, SystemTime)], rerun: &[&str]) {
    assert_eq!(after.len(), 12, "{after:?}");
    for (name, t) in after {
        let old = before.iter().find(|b| &b.0 == name).map(|b| b.1);
        let again = rerun.iter().any(|r| name.starts_with(r));
        assert_eq!(old != Some(*t), again, "{name}: {old:?} then {t:?}");
    }
}

/// Cuts a run's recording in half and removes its exit code, as killing it mid-run leaves
/// it; the run's name.
fn kill(dir: &Path, index: usize) -> String {
    let rec = stamps(dir)[index].0.clone();
    let path = dir.join("runs").join(&rec);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::remove_file(path.with_extension("exit")).unwrap();
    rec.trim_end_matches(".mcap").to_string()
}

/// Copies a sweep directory (its runs and its pointer to the sweep file).
fn copy(from: &Path, to: &Path) {
    std::fs::create_dir_all(to.join("runs")).unwrap();
    std::fs::copy(from.join("sweep.path"), to.join("sweep.path")).unwrap();
    for e in std::fs::read_dir(from.join("runs")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join("runs").join(p.file_name().unwrap())).unwrap();
    }
}

/// 12 runs with readable names, every figure there and finite, and the swept parameters
/// acting: no two runs swim at the same speed, and at each amplitude the self-propelled speed
/// grows with the frequency (the wave travels faster; measured 0.66, 0.88, 1.12 body lengths
/// per unit time at A = 0.004).
#[test]
fn a_local_sweep_gives_a_table_of_every_run() {
    let dir = local_sweep();
    let table = rows(&read(&dir.join("results.csv")));
    assert_eq!(table.len(), 12);
    assert_eq!(table[5]["run"], "0005-A=0.006-omega=14.0-U0=1.3");
    let figures = [
        "mean_thrust",
        "previous_thrust",
        "mean_power",
        "efficiency",
        "recoil_amplitude",
        "self_propelled_speed",
        "max_bending_moment",
        "mean_drag",
    ];
    for row in &table {
        assert_eq!(row["status"], "done");
        for f in figures {
            let v: f64 = row[f].parse().unwrap_or_else(|_| panic!("{f}: {row:?}"));
            assert!(v.is_finite(), "{f}: {row:?}");
        }
    }
    let speed: Vec<f64> = table
        .iter()
        .map(|r| r["self_propelled_speed"].parse().unwrap())
        .collect();
    for (i, a) in speed.iter().enumerate() {
        assert!(speed[..i].iter().all(|b| b != a), "equal speeds: {speed:?}");
    }
    for by_omega in speed.chunks(3) {
        assert!(by_omega.windows(2).all(|w| w[1] > w[0]), "{speed:?}");
    }
    assert!(dir.join("results.parquet").is_file());
}

/// A run whose recording is cut (killed) and one that failed are rerun by `--resume`, and
/// nothing else; the table is the same again.
#[test]
fn resume_reruns_only_the_killed_and_failed_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("copy");
    copy(local_sweep(), &dir);
    let killed = kill(&dir, 3);
    // A failed run: it ended with an error and left no recording.
    let failed = stamps(&dir)[7].0.trim_end_matches(".mcap").to_string();
    std::fs::remove_file(dir.join("runs").join(format!("{failed}.mcap"))).unwrap();
    std::fs::write(dir.join("runs").join(format!("{failed}.exit")), "1\n").unwrap();
    let d = dir.to_str().unwrap();
    let status = undulate(&["sweep", "status", d]);
    let text = String::from_utf8_lossy(&status.stdout);
    assert!(text.contains(&format!("started    3 {killed}")), "{text}");
    assert!(text.contains(&format!("failed     7 {failed}")), "{text}");
    assert!(text.contains("10 done, 1 failed, 1 started"), "{text}");
    let before = stamps(&dir);
    let file = read(&dir.join("sweep.path"));
    let out = undulate(&["sweep", file.trim(), "--dir", d, "--resume", "--jobs", "2"]);
    assert!(out.status.success());
    let mut ran: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.split(' ').next().unwrap().to_string())
        .collect();
    ran.sort();
    assert_eq!(ran, [killed.clone(), failed.clone()]);
    unchanged_but(&before, &stamps(&dir), &[&killed, &failed]);
    assert!(undulate(&["sweep", "collect", d]).status.success());
    assert_eq!(
        read(&dir.join("results.csv")),
        read(&local_sweep().join("results.csv"))
    );
}

/// Through Slurm (one job array, `sbatch --wait`): the same table, number for number; a
/// killed task and `--resume` submit an array of that one task only.
#[test]
fn a_slurm_sweep_gives_the_same_table_and_resumes_one_task() {
    let sbatch = Command::new("sbatch").arg("--version").output().is_ok();
    if !common::required_as(sbatch, "Slurm (sbatch)", "sudo tools/slurm-local.sh") {
        return;
    }
    let local = local_sweep();
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path());
    let dir = tmp.path().join("slurm");
    let (f, d) = (file.to_str().unwrap(), dir.to_str().unwrap());
    let out = undulate(&["sweep", f, "--dir", d, "--slurm", "--wait"]);
    assert!(out.status.success());
    let script = read(&dir.join("slurm/array-0.sh"));
    assert!(script.contains("#SBATCH --array=0-11\n"), "{script}");
    assert!(script.contains("#SBATCH --mem=500M\n"), "{script}");
    assert!(undulate(&["sweep", "collect", d]).status.success());
    let table = read(&dir.join("results.csv"));
    assert_eq!(table, read(&local.join("results.csv")));

    let killed = kill(&dir, 5);
    let before = stamps(&dir);
    let out = undulate(&["sweep", f, "--dir", d, "--slurm", "--wait", "--resume"]);
    assert!(out.status.success());
    let script = read(&dir.join("slurm/array-1.sh"));
    assert!(script.contains("#SBATCH --array=5\n"), "{script}");
    unchanged_but(&before, &stamps(&dir), &[&killed]);
    assert!(undulate(&["sweep", "collect", d]).status.success());
    assert_eq!(read(&dir.join("results.csv")), table);
}

/// Bad sweep files and flags: exit code 2 and one line naming the field.
#[test]
fn bad_sweeps_name_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    for (text, names) in [
        ("[grid]\n\"motion.omegax\" = [1.0]\n", "omegax"),
        (
            "[grid]\n\"motion.A\" = []\n",
            "grid.motion.A: an empty list",
        ),
        (
            "[zip]\n\"motion.A\" = [0.1, 0.2]\n\"motion.k\" = [7.0]\n",
            "zip.motion.k: 1 values, but zip.motion.A has 2",
        ),
        ("[slurm]\nqueue = \"x\"\n", "queue"),
    ] {
        let file = tmp.path().join("bad.toml");
        std::fs::write(&file, format!("base = \"eel-recoil\"\n{text}")).unwrap();
        let out = undulate(&["sweep", file.to_str().unwrap(), "--list"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(names) && err.lines().count() == 1, "{err}");
    }
}

/// The summary figures read back from a recording are those computed from the step records
/// as the run went (the same function on the same numbers), bit for bit.
#[test]
fn the_summary_of_a_recording_is_the_summary_of_its_run() {
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;
    use undulate::record::Sink;
    use undulate::summary::{StepFigures, from_recording, summarise};
    let set: Vec<String> = ["time.periods=3", "time.steps_per_period=40", "body.N=40"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let case = undulate::case::Case::load("eel-beam", &set).unwrap();
    let sim = undulate::sim::Simulation::new(&case).unwrap();
    let dt = sim.dt;
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("eel.mcap");
    let sink = undulate::record::mcap_sink::McapSink::create(
        &path,
        &case,
        undulate::record::topics::Encoding::Json,
    )
    .unwrap();
    let mut sinks: Vec<Box<dyn Sink>> = vec![Box::new(sink)];
    let mut history = Vec::new();
    sim.run(
        &mut sinks,
        |r| {
            history.push(StepFigures::new(
                &r.loads,
                &r.recoil,
                r.drag.as_ref(),
                r.beam.as_ref(),
                r.swim.as_ref(),
            ))
        },
        None,
        &Arc::new(AtomicBool::new(false)),
    )
    .unwrap();
    let live = summarise(&case, dt, &history);
    let (_, read_back) = from_recording(&path).unwrap();
    assert_eq!(read_back, live);
    assert!(live.max_moment.is_some_and(|m| m > 0.0) && live.mean_drag.is_some());
    assert_eq!(live.steps, 120);
}

/// `undulate plot` draws the self-propelled speed against frequency, one line per amplitude, as PNG and SVG; a column that is not in the table is exit code 2.
#[test]
fn plot_draws_a_figure_of_the_table() {
    let table = local_sweep().join("results.csv");
    let tmp = tempfile::tempdir().unwrap();
    for ext in ["png", "svg"] {
        let out = tmp.path().join(format!("speed.{ext}"));
        let o = undulate(&[
            "plot",
            table.to_str().unwrap(),
            "--x",
            "motion.omega",
            "--x2",
            "motion.A",
            "--y",
            "self_propelled_speed",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success());
        let bytes = std::fs::read(&out).unwrap();
        match ext {
            "png" => assert_eq!(&bytes[..4], b"\x89PNG"),
            _ => {
                let svg = String::from_utf8(bytes).unwrap();
                assert!(svg.contains("motion.A = 0.008"), "legend missing");
                assert!(svg.contains("self_propelled_speed against motion.omega"));
            }
        }
    }
    let o = undulate(&[
        "plot",
        table.to_str().unwrap(),
        "--x",
        "motion.omega",
        "--y",
        "speed",
        "--out",
        tmp.path().join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--y speed: no such column"));
}
