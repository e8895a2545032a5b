//! The simulated flow field rebuilt from recordings alone (spec piv.md 7 C): no-penetration
//! and Kelvin at every step, the steady plate against the exact vortex sheet, the frames.

mod common;

use common::undulate;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use undulate::Vec2;
use undulate::field::{FrameKind, Sampling, Snapshot, StepSelector};
use undulate::record::reader::Recording;

fn record(case: &str, dir: &Path, set: &[&str]) -> PathBuf {
    let out = dir.join(format!("{case}.mcap"));
    let mut args = vec!["run", case, "--out", out.to_str().unwrap()];
    for s in set {
        args.extend(["--set", s]);
    }
    let run = undulate(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    out
}

/// What a recording's flow field gives at the collocation points, over every step (spec 7 C3).
#[derive(Default)]
struct Penetration {
    /// Largest normal velocity of the fluid relative to the body.
    worst: f64,
    /// Largest ratio of that velocity to its rounding estimate ([`rounding_estimate`]), and
    /// the ratio where the velocity is largest.
    over_rounding: f64,
    at_worst: f64,
    /// Largest total circulation.
    kelvin: f64,
    steps: u64,
}

/// First-order estimate of the rounding in the normal velocity at `p`: each vortex's
/// velocity Gamma / (2 pi r) moves by Gamma eps |p| / (2 pi r^2) when the difference p - a
/// carries a rounding of eps |p|, and the sum of the terms and the solve that set them round
/// at eps times the sum of their sizes. Near the tiny end panels of cosine panelling
/// (6e-5 l at N = 200) the 1/r^2 makes this 1e-10.
fn rounding_estimate(p: Vec2, at: &[Vec2], gamma: &[f64], v: Vec2) -> f64 {
    let eps = f64::EPSILON;
    at.iter()
        .zip(gamma)
        .map(|(&a, g)| {
            let r = (p - a).norm();
            g.abs() / (2.0 * PI * r) * eps * ((p.norm() + 1.0) / r + 1.0)
        })
        .sum::<f64>()
        + eps * v.norm()
}

/// [`Penetration`] of every step of the recording at `path`, the newest free vortex moved
/// by `shift` (zero for the recording as it is; a control shows the check can fail).
fn penetration_and_kelvin(path: &Path, shift: f64) -> Penetration {
    let mut p = Penetration::default();
    Snapshot::each(&Recording::open(path).unwrap(), |mut snap| {
        if let Some(newest) = snap.wake_at.last_mut() {
            newest.x += shift;
        }
        let b = &snap.body;
        let colloc: Vec<Vec2> =
            b.xc.iter()
                .zip(&b.zc)
                .map(|(&x, &z)| Vec2::new(x, z))
                .collect();
        let q = snap.velocity(&colloc, FrameKind::Lab, Sampling::Solver);
        let (at, gamma) = snap.vortices(FrameKind::Lab);
        for (i, q) in q.iter().enumerate() {
            let v = Vec2::new(b.u[i], b.w[i]);
            let rel = (q - v).dot(&Vec2::new(b.nx[i], b.nz[i])).abs();
            let estimate = rounding_estimate(colloc[i], &at, &gamma, v);
            if rel > p.worst {
                (p.worst, p.at_worst) = (rel, rel / estimate);
            }
            p.over_rounding = p.over_rounding.max(rel / estimate);
        }
        p.kelvin = p.kelvin.max(snap.total_circulation().abs());
        p.steps += 1;
        Ok(())
    })
    .unwrap();
    p
}

/// The field rebuilt from a recording meets no-penetration to rounding at every step. In
/// absolute terms that is 1e-12 where the panels are not tiny; on `saithe-2d`'s cosine panels
/// (end panels 6e-5 l long) it is 8.9e-11 at the leading edge, 0.78 times the first-order
/// rounding estimate there. Everywhere it is within 10 estimates: the largest ratio, 7.2, is
/// at the trailing panel, on 6.6e-14, where the solve's own rounding (its growth factor, not
/// in the estimate) leads; on the other cases below 1. The residual is rounding, not a
/// misplaced vortex: moving the newest vortex by 1e-9 l puts the ratio above 1e5.
#[test]
fn no_penetration_and_kelvin_from_recordings_alone() {
    let dir = tempfile::tempdir().unwrap();
    for (case, set, steps, absolute) in [
        ("wagner", vec![], 500, 1e-12),
        (
            "pitch-heave",
            vec!["body.N=40", "time.steps_per_period=160"],
            800,
            1e-12,
        ),
        ("saithe-2d", vec!["time.periods=2"], 800, 2e-10),
        (
            "saithe-2d",
            vec![
                "time.periods=2",
                "body.panelling=uniform",
                "time.steps_per_period=200",
            ],
            400,
            1e-12,
        ),
    ] {
        let path = record(case, dir.path(), &set);
        let p = penetration_and_kelvin(&path, 0.0);
        eprintln!(
            "{case} {set:?}: {} steps, max |(u - V_b).n| = {:.2e} ({:.2} of the rounding \
             estimate there, {:.2} at most), max |sum Gamma| = {:.2e}",
            p.steps, p.worst, p.at_worst, p.over_rounding, p.kelvin
        );
        assert_eq!(p.steps, steps, "{case}");
        assert!(p.worst <= absolute, "{case}: normal velocity {:e}", p.worst);
        assert!(
            p.over_rounding <= 10.0,
            "{case}: normal velocity {:.2} times its rounding estimate",
            p.over_rounding
        );
        assert!(
            p.kelvin <= 1e-13,
            "{case}: total circulation {:e}",
            p.kelvin
        );
        if case == "pitch-heave" {
            let moved = penetration_and_kelvin(&path, 1e-9);
            eprintln!(
                "{case}, newest vortex moved 1e-9 l: {:.2e} of the rounding estimate",
                moved.over_rounding
            );
            assert!(moved.over_rounding > 1e3, "{}", moved.over_rounding);
        }
    }
}

/// Velocity of the exact steady flat-plate sheet gamma(s) = 2 U sin(alpha) sqrt((l - s)/s)
/// from leading edge `le` to trailing edge `te`, by the trapezoid rule in theta with
/// s = l (1 - cos theta)/2 (the integrand is smooth and even-periodic: spectral accuracy).
fn exact_sheet(p: Vec2, le: Vec2, te: Vec2, speed: f64, alpha: f64) -> Vec2 {
    let n = 4000;
    let l = (te - le).norm();
    let point = undulate::flow::kernel::Kernel {
        model: undulate::flow::kernel::CoreModel::Rankine,
        radius: 0.0,
    };
    (0..=n)
        .map(|i| {
            let theta = PI * i as f64 / n as f64;
            let w = if i == 0 || i == n { 0.5 } else { 1.0 } * PI / n as f64;
            // gamma ds = U l sin(alpha) (1 + cos theta) d theta
            let strength = speed * l * alpha.sin() * (1.0 + theta.cos()) * w;
            let at = le + 0.5 * (1.0 - theta.cos()) * (te - le);
            strength * point.unit_velocity(p, at)
        })
        .fold(Vec2::zeros(), |a, b| a + b)
}

/// Spec 7 C4: the steady plate's field on the circle R = l about mid-chord against the exact
/// sheet; second order in N.
#[test]
fn steady_plate_field_matches_the_exact_sheet() {
    let dir = tempfile::tempdir().unwrap();
    let mut errors = Vec::new();
    for n in [20, 40, 80] {
        let path = record("plate-steady", dir.path(), &[&format!("body.N={n}")]);
        let snap =
            Snapshot::from_recording(&Recording::open(&path).unwrap(), StepSelector::Step(1))
                .unwrap();
        let last = snap.body.x.len() - 1;
        let le = Vec2::new(snap.body.x[0], snap.body.z[0]);
        let te = Vec2::new(snap.body.x[last], snap.body.z[last]);
        let alpha = (le.y - te.y).atan2(te.x - le.x);
        let mid = 0.5 * (le + te);
        let ring: Vec<Vec2> = (0..360)
            .map(|k| mid + Vec2::new((k as f64).to_radians().cos(), (k as f64).to_radians().sin()))
            .collect();
        let model = snap.velocity(&ring, FrameKind::Lab, Sampling::Solver);
        let exact: Vec<Vec2> = ring
            .iter()
            .map(|&p| exact_sheet(p, le, te, 1.0, alpha))
            .collect();
        let scale = exact.iter().map(|q| q.norm()).fold(0.0, f64::max);
        let err = model
            .iter()
            .zip(&exact)
            .map(|(m, e)| (m - e).norm())
            .fold(0.0, f64::max)
            / scale;
        eprintln!(
            "plate-steady N = {n}: alpha = {:.6} rad, max |u - u_exact| / max |u_exact| on R = l: {err:.3e}",
            alpha
        );
        errors.push(err);
    }
    assert!(errors[0] <= 5e-4, "N = 20: {:e}", errors[0]);
    assert!(errors[2] <= 3e-5, "N = 80: {:e}", errors[2]);
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.5..4.5).contains(&ratio), "second order: ratio {ratio}");
    }
}

/// Spec 7 C5: the swimming frame is the lab plus U exactly; in the body frame (with recoil)
/// the fluid's normal velocity relative to the body still vanishes at the collocation points.
#[test]
fn frames() {
    let dir = tempfile::tempdir().unwrap();
    let path = record("saithe-2d", dir.path(), &["time.periods=2"]);
    let rec = Recording::open(&path).unwrap();
    let snap = Snapshot::from_recording(&rec, StepSelector::Step(780)).unwrap();
    let r = snap.recoil.clone().unwrap();
    assert!(r.active && r.theta.abs() > 1e-4, "recoil is on: {r:?}");
    let u = snap.case.speed();
    // Swimming frame.
    let lab_points: Vec<Vec2> = (0..50)
        .map(|i| Vec2::new(-1.5 + 0.05 * i as f64, 0.1 + 0.002 * i as f64))
        .collect();
    let swim_points: Vec<Vec2> = lab_points
        .iter()
        .map(|p| p + Vec2::new(u * snap.t, 0.0))
        .collect();
    for s in [Sampling::Solver, Sampling::Window { wx: 0.04, wz: 0.03 }] {
        let lab = snap.velocity(&lab_points, FrameKind::Lab, s);
        let swim = snap.velocity(&swim_points, FrameKind::Swimming, s);
        let worst = lab
            .iter()
            .zip(&swim)
            .map(|(a, b)| (b - a - Vec2::new(u, 0.0)).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-13, "{s:?}: {worst:e}");
    }
    // Body frame: positions and normals rotate with the frame, the body's own velocity is
    // taken relative to the frame.
    let (s, c) = r.theta.sin_cos();
    let origin = Vec2::new(-u * snap.t + r.r_x, r.r_z);
    let to_body = |v: Vec2| Vec2::new(c * v.x + s * v.y, -s * v.x + c * v.y);
    let b = &snap.body;
    let mut worst = 0.0_f64;
    let colloc: Vec<Vec2> =
        b.xc.iter()
            .zip(&b.zc)
            .map(|(&x, &z)| to_body(Vec2::new(x, z) - origin))
            .collect();
    let q = snap.velocity(&colloc, FrameKind::Body, Sampling::Solver);
    for (i, q) in q.iter().enumerate() {
        let frame_velocity = Vec2::new(-u + r.r_x_dot, r.r_z_dot)
            + r.theta_dot * {
                let arm = Vec2::new(b.xc[i], b.zc[i]) - origin;
                Vec2::new(-arm.y, arm.x)
            };
        let body_velocity = to_body(Vec2::new(b.u[i], b.w[i]) - frame_velocity);
        let normal = to_body(Vec2::new(b.nx[i], b.nz[i]));
        worst = worst.max((q - body_velocity).dot(&normal).abs());
    }
    eprintln!("body frame: max relative normal velocity {worst:.2e}");
    assert!(worst <= 1e-10, "{worst:e}");
}

/// Spec 7 C1: a single Rankine vortex: the windowless field equals the closed form, and a
/// clockwise vortex drives +X flow above it.
#[test]
fn single_rankine_vortex() {
    let dir = tempfile::tempdir().unwrap();
    let path = record("wagner", dir.path(), &["time.steps=1"]);
    let mut snap =
        Snapshot::from_recording(&Recording::open(&path).unwrap(), StepSelector::Step(1)).unwrap();
    snap.loads.gamma.iter_mut().for_each(|g| *g = 0.0);
    snap.wake.gamma = vec![1.0];
    snap.wake_at = vec![Vec2::new(0.3, -0.2)];
    snap.kernel = undulate::flow::kernel::Kernel {
        model: undulate::flow::kernel::CoreModel::Rankine,
        radius: 0.05,
    };
    let axis: Vec<f64> = (0..101).map(|i| -1.0 + 0.02 * i as f64).collect();
    let points = undulate::field::grid_points(&axis, &axis);
    let q = snap.velocity(&points, FrameKind::Lab, Sampling::Solver);
    let closed: Vec<Vec2> = points
        .iter()
        .map(|p| {
            let d = p - Vec2::new(0.3, -0.2);
            let r2 = d.norm_squared().max(0.05 * 0.05);
            Vec2::new(d.y, -d.x) / (2.0 * PI * r2)
        })
        .collect();
    let max = closed.iter().map(|q| q.norm()).fold(0.0, f64::max);
    let worst = q
        .iter()
        .zip(&closed)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-15 * max, "{worst:e} of {max:e}");
    let above = snap.velocity(&[Vec2::new(0.3, 0.0)], FrameKind::Lab, Sampling::Solver)[0];
    assert!(above.x > 0.0, "{above:?}");
}

/// A snapshot read in one walk of the file (`Snapshot::open`) is the one the index-then-read
/// path gives, for a step number, a time (midway between two complete steps), the
/// last step, and a thinned wake schedule where only some steps are complete.
#[test]
fn one_walk_snapshot_equals_the_indexed_one() {
    let dir = tempfile::tempdir().unwrap();
    let path = record(
        "pitch-heave",
        dir.path(),
        &[
            "body.N=40",
            "time.steps_per_period=160",
            "time.periods=1",
            "output.wake_every=7",
        ],
    );
    let rec = Recording::open(&path).unwrap();
    let dt = 1.0 / 160.0;
    for which in [
        StepSelector::Step(71),
        StepSelector::Time(74.5 * dt),
        StepSelector::Time(0.0),
        StepSelector::Last,
    ] {
        let a = Snapshot::open(&path, which).unwrap();
        let b = Snapshot::from_recording(&rec, which).unwrap();
        assert_eq!((a.step, a.t), (b.step, b.t), "{which:?}");
        assert_eq!(a.body.x, b.body.x, "{which:?}");
        assert_eq!(a.loads.gamma, b.loads.gamma, "{which:?}");
        assert_eq!(a.wake.gamma, b.wake.gamma, "{which:?}");
        assert_eq!(a.recoil, b.recoil, "{which:?}");
    }
    let err = Snapshot::open(&path, StepSelector::Step(70)).unwrap_err();
    assert!(format!("{err:#}").contains("--step 70"), "{err:#}");
}

/// Spec 6 `field --rrd`: the sampled field as Rerun entities under field/ on the run's
/// timelines: one arrow per valid node from (x, -z) along scale (u, -w), the longest 1.5
/// spacings long, the vorticity image one pixel per node, the body outline; the CSV written
/// beside it holds the same field.
#[test]
fn field_as_rerun_entities() {
    let dir = tempfile::tempdir().unwrap();
    let path = record("wagner", dir.path(), &["time.steps=20"]);
    let (csv, rrd) = (dir.path().join("f.csv"), dir.path().join("f.rrd"));
    let grid = "-0.5:1.5:0.25,-0.5:0.5:0.25";
    let args = [
        "field",
        path.to_str().unwrap(),
        "--step",
        "20",
        "--grid",
        grid,
        "--eval-core",
        "solver",
        "--out",
        csv.to_str().unwrap(),
        "--rrd",
        rrd.to_str().unwrap(),
    ];
    let o = undulate(&args);
    if !cfg!(feature = "rerun") {
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        return;
    }
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Without --out the field goes to Rerun only: no CSV on standard output.
    let quiet = undulate(
        &args[..8]
            .iter()
            .chain(&args[10..])
            .copied()
            .collect::<Vec<_>>(),
    );
    let said = String::from_utf8_lossy(&quiet.stdout);
    assert!(
        quiet.status.success() && !said.contains("x,z,u,w"),
        "{said}"
    );
    if !common::required(common::python_has("rerun"), "Python rerun-sdk==0.36.3") {
        return;
    }
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 9 * 5);
    let valid: Vec<&Vec<f64>> = rows.iter().filter(|r| r[5] == 1.0).collect();
    assert!(valid.len() >= 20, "{} valid nodes", valid.len());
    let o = std::process::Command::new("python3")
        .args(["tests/python/read_rrd.py", rrd.to_str().unwrap()])
        .args(["/field/velocity", "/field/vorticity", "/field/body"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let last = &report["last"];
    for e in ["/field/velocity", "/field/vorticity", "/field/body"] {
        assert_eq!(report["entities"][e]["steps"][0], 20, "{e}: {report}");
        assert_eq!(last[e]["sim_time"], 400_000_000, "{e}: t = 0.4");
    }
    let pairs = |v: &serde_json::Value| -> Vec<[f64; 2]> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
            .collect()
    };
    let origins = pairs(&last["/field/velocity"]["Arrows2D:origins"]);
    let vectors = pairs(&last["/field/velocity"]["Arrows2D:vectors"]);
    assert_eq!((origins.len(), vectors.len()), (valid.len(), valid.len()));
    let peak = valid.iter().map(|r| r[2].hypot(r[3])).fold(0.0, f64::max);
    let scale = 1.5 * 0.25 / peak;
    for (k, r) in valid.iter().enumerate() {
        assert_eq!(
            origins[k],
            [r[0] as f32 as f64, -r[1] as f32 as f64],
            "node {k}"
        );
        for (got, want) in vectors[k].iter().zip([scale * r[2], -scale * r[3]]) {
            assert!(
                (got - want).abs() <= 1e-6 * peak * scale,
                "node {k}: {got} {want}"
            );
        }
    }
    let format = &last["/field/vorticity"]["Image:format"][0];
    assert_eq!(
        (format["width"].as_u64(), format["height"].as_u64()),
        (Some(9), Some(5))
    );
    assert_eq!(
        last["/field/vorticity"]["Image:buffer"][0]
            .as_array()
            .unwrap()
            .len(),
        3 * 9 * 5
    );
    assert_eq!(
        pairs(
            &last["/field/vorticity"]["Transform3D:translation"][0]
                .as_array()
                .map(|t| serde_json::json!([[t[0], t[1]]]))
                .unwrap()
        )[0],
        [-0.625, -0.625],
        "corner half a spacing outside (x0, -z1)"
    );
    let snap =
        Snapshot::from_recording(&Recording::open(&path).unwrap(), StepSelector::Step(20)).unwrap();
    let strip = pairs(&last["/field/body"]["LineStrips2D:strips"][0]);
    assert_eq!(strip.len(), snap.body.x.len());
    assert_eq!(
        strip[0],
        [snap.body.x[0] as f32 as f64, -snap.body.z[0] as f32 as f64]
    );
}
