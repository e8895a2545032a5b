//! End to end (spec piv.md 7 F, G): the model's own field, sampled as a PIV would, mapped into
//! an experiment's units and orientation (fish facing +x, mirrored, flume), noised, with
//! dropouts, written as a PIVlab ASCII export in image convention; `undulate piv compare`
//! with the right flags must recover it. The `pitch-heave` runs keep the thesis' 40 panels
//! and 160 steps a period, which the steps named below count in.

mod common;

use common::undulate;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use undulate::Vec2;
use undulate::field::{FrameKind, Sampling, Snapshot, StepSelector};
use undulate::piv::write::Writer;
use undulate::piv::{LengthUnit, PivField, SourceInfo, VelocityUnit};
use undulate::record::reader::Recording;

/// The experiment: body length 0.1 m, flume speed 0.2 m/s, nose at this PIV point.
const L: f64 = 0.1;
const U_P: f64 = 0.2;
const AT: [f64; 2] = [0.25, 0.05];
/// Grid spacing of the synthetic PIV in body lengths.
const H: f64 = 0.025;

/// A seeded Gaussian generator (xorshift64* and Box-Muller), so the noise is reproducible.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// The model at `step`, window-averaged on a simulation grid behind the nose, written by hand
/// into PIV coordinates: the fish faces +x, so X runs along -x; mirrored, so Z runs along +y;
/// lengths scale by L/l, velocities by U_p/U, and the flume adds its stream U_p along -x.
fn synthetic_piv(snap: &Snapshot, noise: Option<(u64, f64)>, dropouts: bool) -> PivField {
    let nose = Vec2::new(snap.body.x[0], snap.body.z[0]);
    synthetic_piv_at(snap, nose, noise, dropouts)
}

/// The same with the PIV point AT at `nose` (any reference point), the PIV grid depending
/// only on its lateral position.
fn synthetic_piv_at(
    snap: &Snapshot,
    nose: Vec2,
    noise: Option<(u64, f64)>,
    dropouts: bool,
) -> PivField {
    let (l, u) = (snap.case.body.l, snap.case.speed());
    let xs: Vec<f64> = (0..96).map(|i| nose.x - 0.2 + H * i as f64).collect();
    let zs: Vec<f64> = (0..49).map(|i| -0.6 + H * i as f64).collect();
    let q = snap.velocity_on_grid(
        &xs,
        &zs,
        FrameKind::Lab,
        Sampling::Window {
            wx: 2.0 * H,
            wz: 2.0 * H,
        },
    );
    let rms = (q.iter().map(|q| q.norm_squared()).sum::<f64>() / q.len() as f64).sqrt() * U_P / u;
    let s = L / l;
    // PIV axes: x = AT.x - s (X - X_nose) (descending in X), y = AT.y + s (Z - Z_nose).
    let mut x: Vec<f64> = (0..96).map(|i| AT[0] - s * (-0.2 + H * i as f64)).collect();
    x.reverse();
    let y: Vec<f64> = zs.iter().map(|&pz| AT[1] + s * (pz - nose.y)).collect();
    let (nx, ny) = (x.len(), y.len());
    let mut rng = noise.map(|(seed, _)| Noise(seed));
    let sigma = noise.map_or(0.0, |(_, f)| f * rms);
    let mut f = PivField {
        x,
        y,
        u: vec![0.0; nx * ny],
        v: vec![0.0; nx * ny],
        valid: vec![true; nx * ny],
        flag: vec![1; nx * ny],
        length: LengthUnit::Metre,
        velocity: VelocityUnit::MetrePerSecond,
        time_s: None,
        pulse_dt_s: None,
        extra: BTreeMap::new(),
        source: SourceInfo::default(),
    };
    let mut drop = Noise(99);
    for iz in 0..ny {
        for ix in 0..nx {
            let sim = q[iz * nx + (nx - 1 - ix)];
            let k = iz * nx + ix;
            let mut qu = -sim.x * U_P / u - U_P;
            let mut qv = sim.y * U_P / u;
            if let Some(r) = rng.as_mut() {
                qu += sigma * r.gauss();
                qv += sigma * r.gauss();
            }
            if dropouts && drop.uniform() < 0.05 {
                (qu, qv) = (f64::NAN, f64::NAN);
                f.valid[k] = false;
                f.flag[k] = 0;
            }
            (f.u[k], f.v[k]) = (qu, qv);
        }
    }
    f
}

fn write_pivlab(f: &PivField, path: &Path) {
    std::fs::write(path, Writer::Pivlab.write(f, true)).unwrap();
}

/// Runs `piv compare` and returns metrics.json.
fn compare(
    rec: &Path,
    files: &[PathBuf],
    step: u64,
    mirror: bool,
    out: &Path,
) -> serde_json::Value {
    let step = step.to_string();
    let at = format!("{},{}", AT[0], AT[1]);
    let mut args = vec!["piv", "compare", rec.to_str().unwrap()];
    let files: Vec<&str> = files.iter().map(|f| f.to_str().unwrap()).collect();
    args.extend(&files);
    args.extend([
        "--length",
        "0.1",
        "--speed",
        "0.2",
        "--flow",
        "flume",
        "--direction",
        "+x",
        "--origin",
        "nose",
        "--at",
        &at,
        "--step",
        &step,
        "--out",
        out.to_str().unwrap(),
    ]);
    if mirror {
        args.push("--mirror");
    }
    let run = undulate(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    eprint!("{}", String::from_utf8_lossy(&run.stdout));
    serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap()
}

#[test]
fn synthetic_piv_is_recovered() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("ph.mcap");
    let run = undulate(&[
        "run",
        "pitch-heave",
        "--set",
        "body.N=40",
        "--set",
        "time.steps_per_period=160",
        "--set",
        "time.periods=2",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let recording = Recording::open(&rec).unwrap();
    // Two phases a quarter period apart (160 steps per period).
    for step in [320, 280] {
        let snap = Snapshot::from_recording(&recording, StepSelector::Step(step)).unwrap();
        let file = dir.path().join(format!("piv-{step}.txt"));
        write_pivlab(&synthetic_piv(&snap, Some((step, 0.02)), true), &file);
        let m = compare(
            &rec,
            std::slice::from_ref(&file),
            step,
            true,
            &dir.path().join(format!("out-{step}")),
        );
        let (ri, nrmse) = (
            m["metrics"]["ri"].as_f64().unwrap(),
            m["metrics"]["nrmse"].as_f64().unwrap(),
        );
        eprintln!(
            "step {step}: RI = {ri}, NRMSE = {nrmse}, n = {}",
            m["metrics"]["n"]
        );
        assert!(ri >= 0.99, "RI {ri}");
        assert!(nrmse <= 0.05, "NRMSE {nrmse}");
        // Every model vortex above 10 % of the strongest is found in the PIV within one
        // spacing, with its contour circulation within 10 % where both have one. At the
        // grid's edge (no contour) the ratio is the Gamma2 cores' sums, whose region the noise
        // moves: within 30 % there (26 % for the edge vortex at step 280 since issue 16 moved
        // the shed vortices; 10 % before).
        let sim = m["vortices_simulated"].as_array().unwrap();
        let max = sim
            .iter()
            .map(|v| v["gamma"].as_f64().unwrap().abs())
            .fold(0.0, f64::max);
        assert!(max > 0.0, "the model field has vortices");
        let pairs = m["matching"]["pairs"].as_array().unwrap();
        for (j, v) in sim.iter().enumerate() {
            if v["gamma"].as_f64().unwrap().abs() < 0.1 * max {
                continue;
            }
            let p = pairs
                .iter()
                .find(|p| p["simulated"] == j)
                .unwrap_or_else(|| panic!("model vortex {j} unmatched: {v}"));
            let (dr, ratio) = (
                p["dr"].as_f64().unwrap(),
                p["gamma_ratio"].as_f64().unwrap(),
            );
            assert!(dr <= H, "vortex {j}: dr = {dr}");
            let both_contours = v["contour"] == true
                && m["vortices_measured"][p["measured"].as_u64().unwrap() as usize]["contour"]
                    == true;
            let tolerance = if both_contours { 0.1 } else { 0.3 };
            assert!(
                (ratio - 1.0).abs() <= tolerance,
                "vortex {j}: Gamma ratio {ratio}"
            );
        }
        // The mirror matters: without it every vortex turns and the field does not match.
        let unmirrored = compare(
            &rec,
            std::slice::from_ref(&file),
            step,
            false,
            &dir.path().join(format!("bad-{step}")),
        );
        let ri_bad = unmirrored["metrics"]["ri"].as_f64().unwrap();
        eprintln!("step {step}: without --mirror RI = {ri_bad}");
        // Pinned (seeded noise): a mirrored field read unmirrored anti-correlates.
        let pinned = if step == 320 { -0.8353 } else { -0.7509 };
        assert!(
            (ri_bad - pinned).abs() < 0.01,
            "RI without the mirror {ri_bad}, pinned {pinned}"
        );
        // The README's figure is this comparison (UNDULATE_FIGURE_DIR=docs keeps it).
        if let (280, Some(keep)) = (step, std::env::var_os("UNDULATE_FIGURE_DIR")) {
            let keep = PathBuf::from(keep);
            for name in ["compare.png", "compare.svg"] {
                std::fs::copy(
                    dir.path().join("out-280").join(name),
                    keep.join(format!("piv-{name}")),
                )
                .unwrap();
            }
        }
    }
    // Eight independent noisy copies averaged: the noise falls by sqrt(8).
    let snap = Snapshot::from_recording(&recording, StepSelector::Step(320)).unwrap();
    let files: Vec<PathBuf> = (0..8)
        .map(|i| {
            let file = dir.path().join(format!("copy-{i}.txt"));
            write_pivlab(&synthetic_piv(&snap, Some((1000 + i, 0.02)), false), &file);
            file
        })
        .collect();
    let one = compare(&rec, &files[..1], 320, true, &dir.path().join("one"))["metrics"]["nrmse"]
        .as_f64()
        .unwrap();
    let eight = compare(&rec, &files, 320, true, &dir.path().join("eight"))["metrics"]["nrmse"]
        .as_f64()
        .unwrap();
    eprintln!(
        "NRMSE one copy {one}, eight copies {eight}, ratio {}",
        one / eight
    );
    assert!(
        (one / eight - 8f64.sqrt()).abs() <= 0.5,
        "ratio {}",
        one / eight
    );
}

/// Spec 7 G: every output of `piv compare` is written and readable by others: metrics.json
/// valid against its schema, the CSVs, a non-empty SVG, a PNG of at least 800 x 600, an MCAP
/// Python's `mcap` reads without a null, a .rrd with the piv/ entities; bad input exits 2
/// with one line.
#[test]
fn outputs_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("ph.mcap");
    let run = undulate(&[
        "run",
        "pitch-heave",
        "--set",
        "body.N=40",
        "--set",
        "time.steps_per_period=160",
        "--set",
        "time.periods=1",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let snap =
        Snapshot::from_recording(&Recording::open(&rec).unwrap(), StepSelector::Step(160)).unwrap();
    let file = dir.path().join("piv.txt");
    write_pivlab(&synthetic_piv(&snap, Some((7, 0.02)), true), &file);
    let out = dir.path().join("out");
    let rrd = dir.path().join("c.rrd");
    let head = [
        "piv",
        "compare",
        rec.to_str().unwrap(),
        file.to_str().unwrap(),
    ];
    let flags = mapping_flags(AT);
    let base: Vec<&str> = head
        .into_iter()
        .chain(flags.iter().map(String::as_str))
        .chain(["--step", "160"])
        .collect();
    let mut args = base.clone();
    args.extend([
        "--out",
        out.to_str().unwrap(),
        "--rrd",
        rrd.to_str().unwrap(),
    ]);
    let run = undulate(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for name in [
        "metrics.json",
        "metrics.csv",
        "fields.csv",
        "vortices.csv",
        "compare.svg",
        "compare.png",
        "compare.mcap",
    ] {
        let len = std::fs::metadata(out.join(name))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 100, "{name}: {len} bytes");
    }
    let svg = std::fs::read_to_string(out.join("compare.svg")).unwrap();
    let strokes = svg.matches("<polyline").count() + svg.matches("<line").count();
    assert!(
        svg.contains("PIV") && svg.contains("Model") && strokes > 100,
        "{strokes} strokes"
    );
    let png = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(out.join("compare.png")).unwrap(),
    ))
    .read_info()
    .unwrap();
    let (w, h) = (png.info().width, png.info().height);
    assert!(w >= 800 && h >= 600, "{w} x {h}");
    let fields = std::fs::read_to_string(out.join("fields.csv")).unwrap();
    assert_eq!(
        fields.lines().next(),
        Some("xi,eta,x,z,u_piv,w_piv,u_sim,w_sim,omega_piv,omega_sim,valid")
    );
    assert_eq!(fields.lines().count(), 1 + 96 * 49);
    if common::required(common::python_has("jsonschema"), "Python jsonschema") {
        let schema = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/piv_metrics.json");
        let check = std::process::Command::new("python3")
            .args([
                "-c",
                "import json, sys, jsonschema; jsonschema.validate(json.load(open(sys.argv[1])), json.load(open(sys.argv[2])))",
                out.join("metrics.json").to_str().unwrap(),
                schema,
            ])
            .output()
            .unwrap();
        assert!(
            check.status.success(),
            "{}",
            String::from_utf8_lossy(&check.stderr)
        );
    }
    if common::required(common::python_has("mcap"), "Python's mcap package") {
        let o = std::process::Command::new("python3")
            .args([
                "tests/python/read_mcap.py",
                out.join("compare.mcap").to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for topic in ["/field", "/piv", "/piv_compare"] {
            assert_eq!(report["counts"][topic], 1, "{report}");
            assert_eq!(
                report["nulls"][topic].as_u64().unwrap_or(0),
                0,
                "{topic}: nulls"
            );
        }
    }
    if common::required(common::python_has("rerun"), "Python rerun-sdk==0.36.3") {
        let o = std::process::Command::new("python3")
            .args(["tests/python/read_rrd.py", rrd.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for e in [
            "/piv/measured",
            "/piv/simulated",
            "/piv/difference",
            "/piv/vorticity/measured",
            "/piv/vorticity/simulated",
            "/piv/vortices/measured",
            "/piv/vortices/simulated",
            "/piv_metrics/ri",
            "/piv_metrics/nrmse",
        ] {
            assert!(
                report["entities"].get(e).is_some(),
                "{e} missing: {}",
                report["entities"]
            );
        }
    }
    // A PIV time through --t0: PIV time 0 is simulated time 0, and one PIV second is
    // (U_p / L)(l / U) = 2/3 simulated units here (pitch-heave swims at U = 3): the time of
    // step 80, not the last step.
    let tau = format!("{}", snap.t / 2.0 * 1.5);
    let mut args: Vec<&str> = base
        .iter()
        .copied()
        .filter(|a| *a != "--step" && *a != "160")
        .collect();
    let timed = dir.path().join("timed");
    args.extend([
        "--t0",
        "0,0",
        "--piv-time",
        &tau,
        "--out",
        timed.to_str().unwrap(),
    ]);
    let run = undulate(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(timed.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["step"], 80);
    assert!(
        m["dt_match"].as_f64().unwrap().abs() < 1e-12,
        "{}",
        m["dt_match"]
    );
    // Bad input: one line naming the flag or file, exit 2.
    let ragged = dir.path().join("ragged.txt");
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines: Vec<&str> = text.split("\r\n").collect();
    lines.remove(10);
    std::fs::write(&ragged, lines.join("\r\n")).unwrap();
    // The argument list with the value of `flag` (or the argument `flag` itself, for a
    // file) replaced.
    let swap = |flag: &str, value: &str| -> Vec<String> {
        let mut a: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        let i = a.iter().position(|s| s == flag).unwrap();
        a[if flag.starts_with("--") { i + 1 } else { i }] = value.to_string();
        a.extend([
            "--out".into(),
            dir.path().join("bad").to_str().unwrap().into(),
        ]);
        a
    };
    let ragged_s = ragged.to_str().unwrap().to_string();
    let file_s = file.to_str().unwrap().to_string();
    for (args, says) in [
        (swap("--speed", "-1"), "--speed"),
        (swap("--direction", "sideways"), "--direction"),
        (swap("--at", "0.1"), "--at"),
        (swap("--step", "99999"), "--step 99999"),
        (swap(&file_s, &ragged_s), "not a full rectilinear grid"),
        (swap("--flow", "river"), "--flow"),
    ] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = undulate(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        if says != "--flow" {
            assert_eq!(err.trim().lines().count(), 1, "{err}");
        }
    }
}

/// Runs undulate, which must succeed; returns its standard output.
fn run_ok(args: &[&str]) -> String {
    let o = undulate(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// The mapping flags of the synthetic PIV (fish facing +x, mirrored, flume).
fn mapping_flags(at: [f64; 2]) -> Vec<String> {
    [
        "--length",
        "0.1",
        "--speed",
        "0.2",
        "--flow",
        "flume",
        "--direction",
        "+x",
        "--mirror",
        "--at",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([format!("{},{}", at[0], at[1])])
    .collect()
}

/// `field --like` samples the model on a PIV file's grid through the compare mapping and
/// gives it in the PIV's units: on the noise-free synthetic PIV it reproduces the file.
/// `--fit-offset` finds a known error of `--at` within a grid spacing and leaves the
/// headline metrics alone; `--median-test` catches planted outliers.
#[test]
fn field_like_fit_offset_and_median_test() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("ph.mcap");
    run_ok(&[
        "run",
        "pitch-heave",
        "--set",
        "body.N=40",
        "--set",
        "time.steps_per_period=160",
        "--set",
        "time.periods=1",
        "--out",
        rec.to_str().unwrap(),
    ]);
    let snap =
        Snapshot::from_recording(&Recording::open(&rec).unwrap(), StepSelector::Step(120)).unwrap();
    let clean = synthetic_piv(&snap, None, false);
    let file = dir.path().join("clean.txt");
    write_pivlab(&clean, &file);
    let like = dir.path().join("like.csv");
    let mut args: Vec<String> = ["field", rec.to_str().unwrap(), "--step", "120", "--like"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(file.to_str().unwrap().into());
    args.extend(mapping_flags(AT));
    args.extend(["--body-margin".into(), "0".into()]);
    args.extend(["--out".into(), like.to_str().unwrap().into()]);
    run_ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    // The file as undulate reads it (y up): the model must give back its vectors.
    let read = undulate::piv::read(&file, &Default::default()).unwrap();
    let text = std::fs::read_to_string(&like).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,y,u,v,omega,valid"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), read.u.len());
    let max = read.u.iter().map(|u| u.abs()).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for (k, r) in rows.iter().enumerate() {
        let (ix, iy) = (k % read.nx(), k / read.nx());
        assert_eq!((r[0], r[1]), (read.x[ix], read.y[iy]));
        if r[5] == 0.0 {
            // Only a node on the body itself (the nose, at --at) is outside a zero margin.
            assert_eq!((r[0], r[1]), (AT[0], AT[1]));
            continue;
        }
        worst = worst
            .max((r[2] - read.u[k]).abs())
            .max((r[3] - read.v[k]).abs());
    }
    eprintln!("field --like: max |model - file| = {worst:e} m/s (max |u| {max})");
    assert!(worst <= 1e-6 * max, "{worst}");

    // --at off by d (m): the fitted offset is (d . e_X, d . e_Z) l / L = (-d_x, d_y) * 10.
    let d = [0.004, -0.003];
    let wrong = [AT[0] + d[0], AT[1] + d[1]];
    let noisy = dir.path().join("noisy.txt");
    write_pivlab(&synthetic_piv(&snap, Some((5, 0.02)), true), &noisy);
    let base = |out: &Path, extra: &[&str]| -> serde_json::Value {
        let mut a: Vec<String> = ["piv", "compare", rec.to_str().unwrap()]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.push(noisy.to_str().unwrap().into());
        a.extend(mapping_flags(wrong));
        a.extend(["--step", "120", "--out", out.to_str().unwrap()].map(String::from));
        a.extend(extra.iter().map(|s| s.to_string()));
        eprint!(
            "{}",
            run_ok(&a.iter().map(String::as_str).collect::<Vec<_>>())
        );
        json(&out.join("metrics.json"))
    };
    let plain = base(&dir.path().join("plain"), &[]);
    let fitted = base(&dir.path().join("fit"), &["--fit-offset", "0.1"]);
    let f = &fitted["fit_offset"];
    let (dx, dz) = (f["dx"].as_f64().unwrap(), f["dz"].as_f64().unwrap());
    eprintln!(
        "fit offset ({dx}, {dz}), want ({}, {}); RI {} there, {} at zero; {} samplings",
        -d[0] * 10.0,
        d[1] * 10.0,
        f["ri"],
        f["ri_at_zero"],
        f["evaluations"]
    );
    assert!((dx + d[0] * 10.0).abs() <= H && (dz - d[1] * 10.0).abs() <= H);
    assert!(f["ri"].as_f64().unwrap() > f["ri_at_zero"].as_f64().unwrap());
    assert_eq!(
        fitted["metrics"], plain["metrics"],
        "headline metrics unchanged"
    );
    assert!(plain.get("fit_offset").is_none());

    // Planted outliers in the clean file: the median test finds them all.
    let mut spiked = clean.clone();
    let planted: Vec<usize> = (0..12)
        .map(|i| (3 + 3 * i) * spiked.nx() + 10 + 7 * i)
        .collect();
    for &k in &planted {
        spiked.u[k] += 0.1;
        spiked.v[k] -= 0.05;
    }
    let spiked_file = dir.path().join("spiked.txt");
    write_pivlab(&spiked, &spiked_file);
    let mut a: Vec<String> = ["piv", "compare", rec.to_str().unwrap()]
        .iter()
        .map(|s| s.to_string())
        .collect();
    a.push(spiked_file.to_str().unwrap().into());
    a.extend(mapping_flags(AT));
    let out = dir.path().join("median");
    a.extend(
        [
            "--step",
            "120",
            "--median-test",
            "--out",
            out.to_str().unwrap(),
        ]
        .map(String::from),
    );
    eprint!(
        "{}",
        run_ok(&a.iter().map(String::as_str).collect::<Vec<_>>())
    );
    let m = json(&out.join("metrics.json"));
    let mt = &m["median_test"];
    eprintln!("median test: {mt}");
    assert_eq!(mt["eps_basis"], "quarter-window");
    let outliers = mt["outliers"].as_u64().unwrap() as usize;
    assert_eq!(
        outliers,
        planted.len(),
        "every planted outlier and nothing else"
    );
    assert!(m["metrics"]["ri"].as_f64().unwrap() >= 0.99);
    let fields = std::fs::read_to_string(out.join("fields.csv")).unwrap();
    let rows: Vec<&str> = fields.lines().skip(1).collect();
    for &k in &planted {
        // The planted node is not compared: its valid column is 0.
        let (ix, iy) = (k % spiked.nx(), k / spiked.nx());
        let row = rows[iy * spiked.nx() + ix];
        assert!(row.ends_with(",0"), "node {k} still compared: {row}");
    }

    // Bad values: one line naming the flag, exit 2.
    for (extra, says) in [
        (vec!["--median-test", "0.1,0"], "--median-test"),
        (vec!["--fit-offset", "5"], "--fit-offset"),
        (vec!["--phase-bins", "4"], "--phase-bins"),
    ] {
        let mut a: Vec<String> = ["piv", "compare", rec.to_str().unwrap()]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.push(noisy.to_str().unwrap().into());
        a.extend(mapping_flags(AT));
        a.extend(["--out", dir.path().join("bad").to_str().unwrap()].map(String::from));
        a.extend(extra.iter().map(|s| s.to_string()));
        let o = undulate(&a.iter().map(String::as_str).collect::<Vec<_>>());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(
            err.contains(says) && err.trim().lines().count() == 1,
            "{err}"
        );
    }
}

/// Phase of PIV frames (spec 3.5): frames of the model's last cycle at four phases, three
/// noisy copies each, with PIV times tau = t / 2 + 0.3 and the experiment's phase zeros
/// (the model's tail up-crossings in PIV time, or a tail track): each frame's phase finds the
/// model's step, and `--phase-bins 4` compares every bin's mean with the model there.
#[test]
fn phase_bins_match_the_model_phase() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("ph.mcap");
    run_ok(&[
        "run",
        "pitch-heave",
        "--set",
        "body.N=40",
        "--set",
        "time.steps_per_period=160",
        "--set",
        "time.periods=3",
        "--out",
        rec.to_str().unwrap(),
    ]);
    let recording = Recording::open(&rec).unwrap();
    let (mut t, mut z) = (Vec::new(), Vec::new());
    Snapshot::each(&recording, |s| {
        t.push(s.t);
        z.push(*s.body.z.last().unwrap());
        Ok(())
    })
    .unwrap();
    let c = undulate::piv::phase::up_crossings(&t, &z);
    let tau = |t: f64| t / 2.0 + 0.3;
    let (c0, c1) = (c[c.len() - 2], c[c.len() - 1]);
    let (mut files, mut times, mut steps) = (Vec::new(), Vec::new(), Vec::new());
    let mut fields = Vec::new();
    for b in 0..4 {
        let phase = (b as f64 + 0.5) / 4.0;
        let snap = Snapshot::from_recording(&recording, StepSelector::Time(c0 + phase * (c1 - c0)))
            .unwrap();
        for copy in 0..3 {
            let file = dir.path().join(format!("b{b}-{copy}.txt"));
            // The reference point of --origin mean-nose (the PIV grid the same for all).
            let r_x = snap.recoil.as_ref().map_or(0.0, |r| r.r_x);
            let mean_nose = Vec2::new(-snap.case.speed() * snap.t + r_x, 0.0);
            let field = synthetic_piv_at(&snap, mean_nose, Some((100 * b + copy + 1, 0.02)), true);
            write_pivlab(&field, &file);
            fields.push(field);
            files.push(file.to_str().unwrap().to_string());
            times.push(format!("{}", tau(snap.t)));
            steps.push(snap.step);
        }
    }
    let zeros: Vec<String> = c.iter().map(|&t| format!("{}", tau(t))).collect();
    let run = |files: &[String], times: &[String], extra: &[String], out: &Path| {
        let mut a: Vec<String> = vec!["piv".into(), "compare".into(), rec.to_str().unwrap().into()];
        a.extend(files.iter().cloned());
        a.extend(mapping_flags(AT));
        a.extend(["--origin".into(), "mean-nose".into()]);
        a.extend(["--piv-time".into(), times.join(",")]);
        a.extend(extra.iter().cloned());
        a.extend(["--out".into(), out.to_str().unwrap().into()]);
        eprint!(
            "{}",
            run_ok(&a.iter().map(String::as_str).collect::<Vec<_>>())
        );
        json(&out.join("metrics.json"))
    };
    // One frame: its phase picks its own step.
    let one = run(
        &files[3..4],
        &times[3..4],
        &["--phase-zero".into(), zeros.join(",")],
        &dir.path().join("one"),
    );
    assert_eq!(one["step"], steps[3]);
    assert!((one["piv_phase_deg"].as_f64().unwrap() - 135.0).abs() < 360.0 / 160.0);
    // Four bins of three frames.
    let binned = run(
        &files,
        &times,
        &[
            "--phase-zero".into(),
            zeros.join(","),
            "--phase-bins".into(),
            "4".into(),
        ],
        &dir.path().join("bins"),
    );
    let rows = binned["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for (b, r) in rows.iter().enumerate() {
        let m = &r["metrics"];
        let (ri, nrmse, var) = (
            m["ri"].as_f64().unwrap(),
            m["nrmse"].as_f64().unwrap(),
            r["variability"].as_f64().unwrap(),
        );
        eprintln!(
            "bin {b}: RI = {ri}, NRMSE = {nrmse}, variability = {var}, steps {}",
            r["model_steps"]
        );
        assert_eq!(
            r["frames"],
            serde_json::json!([3 * b, 3 * b + 1, 3 * b + 2])
        );
        assert_eq!(r["model_steps"], serde_json::json!(vec![steps[3 * b]; 3]));
        assert!(
            ri >= 0.99 && nrmse <= 0.05,
            "bin {b}: RI {ri}, NRMSE {nrmse}"
        );
        assert!(var > 0.0 && var < 0.1, "bin {b}: variability {var}");
        assert!(
            dir.path()
                .join(format!("bins/bin-{b}/compare.png"))
                .exists()
        );
    }
    let csv = std::fs::read_to_string(dir.path().join("bins/metrics.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    // The same phases from a tail track (PIV axes: mirrored, so y runs along Z).
    let track = dir.path().join("track.csv");
    let mut text = String::from("tau,x_tail,y_tail\n");
    for (t, z) in t.iter().zip(&z) {
        text += &format!("{},{},{}\n", tau(*t), 0.1, AT[1] + L * z);
    }
    std::fs::write(&track, text).unwrap();
    let tracked = run(
        &files,
        &times,
        &[
            "--tail-track".into(),
            track.to_str().unwrap().into(),
            "--phase-bins".into(),
            "4".into(),
        ],
        &dir.path().join("track"),
    );
    let phases = |m: &serde_json::Value| -> Vec<f64> {
        m["frame_phase_deg"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_f64().unwrap())
            .collect()
    };
    for (a, b) in phases(&binned).iter().zip(phases(&tracked)) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    // --phase-bins without phase zeros, a bad zero list, too many model cycles: exit 2.
    for (extra, says) in [
        (vec!["--phase-bins", "4"], "--phase-bins"),
        (vec!["--phase-zero", "1"], "--phase-zero"),
        (
            vec![
                "--phase-zero",
                &zeros.join(","),
                "--phase-bins",
                "4",
                "--model-cycles",
                "9",
            ],
            "--model-cycles: the recording has 2 complete",
        ),
    ] {
        let mut a: Vec<String> = vec!["piv".into(), "compare".into(), rec.to_str().unwrap().into()];
        a.extend(files.iter().cloned());
        a.extend(mapping_flags(AT));
        a.extend(["--origin".into(), "mean-nose".into()]);
        a.extend(["--piv-time".into(), times.join(",")]);
        a.extend(extra.iter().map(|s| s.to_string()));
        a.extend([
            "--out".into(),
            dir.path().join("bad").to_str().unwrap().into(),
        ]);
        let o = undulate(&a.iter().map(String::as_str).collect::<Vec<_>>());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(
            err.contains(says) && err.trim().lines().count() == 1,
            "{err}"
        );
    }
    // `--piv-frames`: the twelve frames as the zones of one Tecplot file, each zone's time
    // its SOLUTIONTIME, bin exactly as the twelve single-zone files do.
    let tecplot = |f: &PivField, tau: &str| -> String {
        let text = Writer::TecplotPoint.write(f, false);
        text.replacen(
            "DATAPACKING=POINT",
            &format!("DATAPACKING=POINT, SOLUTIONTIME={tau}"),
            1,
        )
    };
    let mut zones = String::new();
    let mut singles = Vec::new();
    for (k, (f, tau)) in fields.iter().zip(&times).enumerate() {
        let text = tecplot(f, tau);
        let file = dir.path().join(format!("zone{k}.dat"));
        std::fs::write(&file, &text).unwrap();
        singles.push(file.to_str().unwrap().to_string());
        zones += if k == 0 {
            &text
        } else {
            &text[text.find("ZONE").unwrap()..]
        };
    }
    let multi = dir.path().join("zones.dat");
    std::fs::write(&multi, zones).unwrap();
    let by_phase = |files: &[String], extra: &[&str], out: &str| {
        let mut a: Vec<String> = vec!["piv".into(), "compare".into(), rec.to_str().unwrap().into()];
        a.extend(files.iter().cloned());
        a.extend(mapping_flags(AT));
        a.extend(["--origin", "mean-nose", "--phase-zero", &zeros.join(",")].map(String::from));
        a.extend(extra.iter().map(|s| s.to_string()));
        a.extend([
            "--out".into(),
            dir.path().join(out).to_str().unwrap().into(),
        ]);
        let o = undulate(&a.iter().map(String::as_str).collect::<Vec<_>>());
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let bins = ["--phase-bins", "4"];
    assert_eq!(by_phase(&singles, &bins, "singles").0, Some(0));
    let all = [&bins[..], &["--piv-frames", "all"]].concat();
    assert_eq!(
        by_phase(&[multi.to_str().unwrap().into()], &all, "multi").0,
        Some(0)
    );
    // The rows but for their output directory.
    let rows = |out: &str| {
        let mut rows = json(&dir.path().join(out).join("metrics.json"))["rows"].clone();
        for r in rows.as_array_mut().unwrap() {
            r.as_object_mut().unwrap().remove("dir");
        }
        rows
    };
    let (from_files, from_zones) = (rows("singles"), rows("multi"));
    for (a, b) in from_files
        .as_array()
        .unwrap()
        .iter()
        .zip(from_zones.as_array().unwrap())
    {
        for (k, v) in a.as_object().unwrap() {
            assert_eq!(v, &b[k], "bin {}: {k}", a["bin"]);
        }
    }
    assert_eq!(from_files, from_zones);
    assert!((rows("multi")[0]["metrics"]["ri"].as_f64().unwrap()) >= 0.99);
    // A range picks frames by index; a frame past the last or a bad index is exit 2.
    let some = [&bins[..], &["--piv-frames", "0:5"]].concat();
    assert_eq!(
        by_phase(&[multi.to_str().unwrap().into()], &some, "some").0,
        Some(0)
    );
    assert_eq!(
        json(&dir.path().join("some/metrics.json"))["frame_phase_deg"]
            .as_array()
            .map(Vec::len),
        Some(6)
    );
    for (sel, says) in [
        (
            "12",
            "--piv-frames 12: frame 12 not in the file (frames 0 to 11)",
        ),
        ("3:1", "--piv-frames 3:1: the range is empty (3 > 1)"),
        ("x", "--piv-frames x: 'x' is not a frame index"),
    ] {
        let (code, err) = by_phase(
            &[multi.to_str().unwrap().into()],
            &["--piv-frames", sel],
            "bad",
        );
        assert_eq!(code, Some(2), "{err}");
        assert!(
            err.contains(says) && err.trim().lines().count() == 1,
            "{err}"
        );
    }
}
