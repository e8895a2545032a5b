//! The 3D vortex-ring lattice through the runner, on its built-in cases (spec section 8,
//! criteria 8 and 9).

mod common;

use std::f64::consts::PI;
use undulate::case::Case;
use undulate::flow::panel2d::Panels;
use undulate::record::reader::Recording;
use undulate::record::{Body, Loads, Wake};
use undulate::sim::Simulation;

/// The recorded lift and thrust coefficients of every step of a case.
fn run(name: &str, overrides: &[&str]) -> (Vec<f64>, Vec<f64>, f64) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let case = Case::load(name, &overrides).unwrap();
    let mut sim = Simulation::new(&case).unwrap();
    let start = std::time::Instant::now();
    let (mut cl, mut ct) = (Vec::new(), Vec::new());
    for _ in 0..sim.steps {
        let rec = sim.advance().unwrap();
        cl.push(rec.loads.cl);
        ct.push(rec.loads.ct);
    }
    (cl, ct, start.elapsed().as_secs_f64())
}

/// `impulsive3d` (AR 4, 8 x 8 half, free wake) reaches the steady lift of the same lattice
/// (`plate3d-steady` at the same panels) within 1% by 40 half-chords travelled (criterion 8).
#[test]
fn impulsive_start_reaches_the_steady_lattice_lift() {
    let (steady, _, _) = run(
        "plate3d-steady",
        &["body.N=8", "flow.n_span=8", "flow.panelling_y=\"uniform\""],
    );
    let (cl, _, secs) = run("impulsive3d", &[]);
    let last = *cl.last().unwrap();
    let err = last / steady[0] - 1.0;
    println!(
        "impulsive3d: C_L at s = 40 {last:.5}, steady {:.5}: {:+.3}% ({secs:.2} s, {} steps)",
        steady[0],
        100.0 * err,
        cl.len()
    );
    assert!(
        cl[0] > steady[0],
        "the first-step added-mass spike is positive"
    );
    assert!(err.abs() < 0.01, "{err}");
}

/// `heave-ar8`: last-period mean thrust coefficient within 3% of PteraSoftware 5.1.0 on the
/// same case, free wake 0.0080174 and prescribed 0.0080180 (criterion 9).
#[test]
fn heave_ar8_thrust_matches_pterasoftware() {
    for (overrides, reference, label) in [
        (&[][..], 0.0080174, "free"),
        (&["wake.rollup=false"][..], 0.0080180, "prescribed"),
    ] {
        let (_, ct, secs) = run("heave-ar8", overrides);
        let last = &ct[ct.len() - 25..];
        let mean = last.iter().sum::<f64>() / last.len() as f64;
        let err = mean / reference - 1.0;
        println!(
            "heave-ar8 {label} wake: mean C_T {mean:.6} against {reference}: {:+.2}% ({secs:.2} s)",
            100.0 * err
        );
        assert!(err.abs() < 0.03, "{label}: {mean} vs {reference}");
    }
}

/// A waving plate of AR 4 (Table 4.1's wave at five times its amplitude), 10 x 4 rings on the
/// half span, free wake, the body's mass 0.065 per unit span over the whole span, recoil
/// (R, Theta) from t = T.
const WAVING3D_RECOIL: &str = include_str!("data/waving3d-recoil.toml");

/// Recoil on a 3D case (criteria 14 and 16): after t_r the lateral-force and moment
/// residuals (inertia included) are below 1e-9 of the peak force every step, and a trial is
/// pure: re-evaluating it gives identical loads and leaves the lattice's state unchanged.
#[test]
fn recoil_balances_the_lattice_and_trials_are_pure() {
    let case = Case::parse(WAVING3D_RECOIL, &[]).unwrap();
    let mut sim = Simulation::new(&case).unwrap();
    let mut recs = Vec::new();
    for _ in 0..sim.steps {
        recs.push(sim.advance().unwrap());
        if recs.len() == 30 {
            let before = sim.model_state();
            let a = sim.trial_loads().unwrap();
            for _ in 0..3 {
                sim.trial_loads().unwrap();
            }
            assert_eq!(a, sim.trial_loads().unwrap(), "two trials differ");
            assert_eq!(sim.model_state(), before, "a trial changed the lattice");
        }
    }
    let peak = recs
        .iter()
        .map(|r| r.loads.lift.abs().max(r.loads.thrust.abs()))
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for r in recs.iter().filter(|r| r.recoil.active) {
        worst = worst
            .max(r.recoil.residual_z.abs())
            .max(r.recoil.residual_moment.abs());
    }
    let active = recs.iter().filter(|r| r.recoil.active).count();
    let theta = recs
        .iter()
        .map(|r| r.recoil.theta.abs())
        .fold(0.0, f64::max);
    println!(
        "3D recoil: {active} steps active, largest residual {:.1e} of the peak force {peak:.3e}, |Theta| up to {theta:.2e}",
        worst / peak
    );
    assert!(active >= 20);
    assert!(theta > 0.0);
    assert!(worst < 1e-9 * peak, "{worst} vs peak {peak}");
}

/// At large aspect ratio the impulsive start follows the 2D panel code (criterion 8, second
/// part): C_L(t) / C_L(inf) of the lattice (8 chordwise, 16 sine strips on the half span,
/// frozen wake) against the 2D code's at the same N = 8 and U dt = l / 8 (uniform panels,
/// the vortex shed a quarter step back, frozen wake), at s = 1, 2, 5, 10, 20 half-chords,
/// each normalised by its own steady lift: within 3% at AR 400 at every s. The gap at AR 40
/// is the finite span's (the steady lift is 2/AR lower, the starting lift hardly, Jones
/// 1940), so from s = 5 on, where the circulation has built up, it must close as 1/AR.
/// Before that the lift is the added mass's and the gap is the two codes' near wake: the 2D
/// code keeps each shed vortex at the centroid of its step's sheet, the lattice its row at
/// k U dt (as PteraSoftware); at AR 400, s = 1 the gap is -1.64%, -1.23% and -0.76% at
/// N = 8, 16 and 32 (U dt = l / N), so it goes with the step.
#[test]
fn impulsive_start_at_large_aspect_ratio_follows_2d() {
    let flat = [
        "body.N=8",
        "body.panelling=\"uniform\"",
        "time.dt=0.125",
        "wake.rollup=false",
    ];
    let (cl2, _, _) = run("wagner", &flat);
    let (steady2, _, _) = run("plate-steady", &flat[..3]);
    // The largest gap at every s and from s = 5 on.
    let gap = |ar: f64| {
        let lattice = [
            format!("flow.aspect_ratio={ar:?}"),
            "flow.n_span=16".to_string(),
            "flow.panelling_y=\"sine\"".to_string(),
            "wake.rollup=false".to_string(),
        ];
        let l: Vec<&str> = lattice.iter().map(|s| s.as_str()).collect();
        let (cl3, _, _) = run("impulsive3d", &l);
        let (steady3, _, _) = run("plate3d-steady", &["body.N=8", l[0], l[1]]);
        let (mut worst, mut late): (f64, f64) = (0.0, 0.0);
        for s in [1.0, 2.0, 5.0, 10.0, 20.0] {
            let k = (s / 2.0 / 0.125) as usize - 1;
            let (r3, r2) = (cl3[k] / steady3[0], cl2[k] / steady2[0]);
            println!(
                "AR {ar}, s = {s}: 3D {r3:.4}, 2D {r2:.4}: {:+.2}%",
                100.0 * (r3 / r2 - 1.0)
            );
            worst = worst.max((r3 / r2 - 1.0).abs());
            if s >= 5.0 {
                late = late.max((r3 / r2 - 1.0).abs());
            }
        }
        (worst, late)
    };
    let ((g40, late40), (g400, late400)) = (gap(40.0), gap(400.0));
    println!(
        "largest gap: AR 40 {:.2}%, AR 400 {:.2}%; from s = 5: {:.2}%, {:.2}%",
        100.0 * g40,
        100.0 * g400,
        100.0 * late40,
        100.0 * late400
    );
    assert!(g400 < 0.03, "{g400}");
    assert!(
        late400 < 0.2 * late40,
        "the gap closes as 1/AR: {late40} -> {late400}"
    );
}

/// Heave at AR 40 (criterion 10, its thrust part): 16 x 16 rings on the half span (sine
/// strips), 50 steps a period, prescribed wake; the last-period mean C_T within 2% of the
/// spec's [proto] 0.008955 and at least 0.93 of Garrick's 0.009457; the thrust is the
/// suction alone (the plate stays parallel to X), to 1e-12.
#[test]
fn heave_ar40_thrust_approaches_garrick() {
    let overrides: Vec<String> = [
        "body.N=16",
        "flow.n_span=16",
        "flow.aspect_ratio=40.0",
        "flow.panelling_y=\"sine\"",
        "time.steps_per_period=50",
        "wake.rollup=false",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let case = Case::load("heave-ar8", &overrides).unwrap();
    let mut sim = Simulation::new(&case).unwrap();
    let (mut ct, mut worst) = (Vec::new(), 0.0f64);
    for _ in 0..sim.steps {
        let rec = sim.advance().unwrap();
        worst =
            worst.max((rec.loads.thrust - rec.loads.suction).abs() / rec.loads.suction.max(1e-300));
        ct.push(rec.loads.ct);
    }
    let last = &ct[ct.len() - 50..];
    let mean = last.iter().sum::<f64>() / 50.0;
    println!(
        "heave AR 40: mean C_T {mean:.6} ({:+.2}% on 0.008955, {:.3} of Garrick); thrust - suction {worst:.1e}",
        100.0 * (mean / 0.008955 - 1.0),
        mean / 0.009457
    );
    assert!((mean / 0.008955 - 1.0).abs() < 0.02, "{mean}");
    assert!(mean / 0.009457 >= 0.93, "{mean}");
    assert!(worst < 1e-12, "{worst}");
}

/// Every data message of a recording as the reader hands it out: topic, step and JSON.
fn messages(path: &std::path::Path) -> Vec<(String, u64, serde_json::Value)> {
    let mut out = Vec::new();
    Recording::open(path)
        .unwrap()
        .for_each_message(|topic, _, json| {
            if !topic.starts_with("/scene/") {
                out.push((topic.to_string(), json["step"].as_u64().unwrap(), json));
            }
            Ok(())
        })
        .unwrap();
    out
}

/// `a` equals `b` to `rel` of `scale`.
fn close(a: f64, b: f64, rel: f64, scale: f64) -> bool {
    (a - b).abs() <= rel * scale
}

/// A `heave-ar8` recording read back (JSON and protobuf alike): `/body` holds the half
/// body's (N_X + 1) x (N_Y + 1) panel corners and N_X x N_Y collocation points row-major,
/// its first span station the centre section; `/wake`, on the case's schedule (every 5th
/// step), the ring lattice with a row more every step and the nodes and strengths to match;
/// `/loads` the strip distribution along s_X: strip forces along the normals, equal to the
/// strip's spanwise-integrated pressure jump over its length, which with the suction sum to
/// the lift and thrust to 1e-12; `export` writes the wake's nodes.
#[test]
fn heave_ar8_recording_holds_the_lattice_its_wake_and_strip_loads() {
    let dir = tempfile::tempdir().unwrap();
    let file = |e: &str| dir.path().join(format!("{e}.mcap"));
    for e in ["json", "protobuf"] {
        let out = file(e);
        common::undulate_ok(&[
            "run",
            "heave-ar8",
            "--set",
            "time.periods=1",
            "--encoding",
            e,
            "--out",
            out.to_str().unwrap(),
        ]);
    }
    let json = messages(&file("json"));
    assert_eq!(json, messages(&file("protobuf")));
    let case = Case::load("heave-ar8", &["time.periods=1".to_string()]).unwrap();
    let panels = Panels::new(case.body.n, case.body.panelling, case.body.l);
    let span = case.flow.span(&panels).unwrap().y;
    let (nc, ns) = (case.body.n, span.len() - 1);
    let (nodes, rings) = ((nc + 1) * (ns + 1), nc * ns);
    let (mut wake_steps, mut wake_nodes) = (Vec::new(), 0);
    let mut body = Body::default();
    for (topic, step, m) in json {
        match topic.as_str() {
            "/body" => {
                body = serde_json::from_value(m).unwrap();
                assert_eq!((body.n_chord, body.n_span), (nc as u64, ns as u64));
                for v in [&body.s, &body.x, &body.y, &body.z] {
                    assert_eq!(v.len(), nodes);
                }
                for v in [&body.xc, &body.yc, &body.zc, &body.sc, &body.nx, &body.nz] {
                    assert_eq!(v.len(), rings);
                }
                // Row i of the corners is the chordwise node i at every strip edge.
                for k in 0..nodes {
                    let (i, j) = (k / (ns + 1), k % (ns + 1));
                    assert_eq!(body.y[k], span[j]);
                    assert_eq!(body.z[k], body.z[i * (ns + 1)]);
                }
                assert_eq!(body.section().x.len(), nc + 1);
            }
            "/wake" => {
                let w: Wake = serde_json::from_value(m).unwrap();
                wake_steps.push(step);
                let rows = step as usize - 1;
                assert_eq!((w.n_rows as usize, w.n_span as usize), (rows, ns));
                assert_eq!(w.gamma.len(), rows * ns);
                let n = if rows > 0 { (rows + 1) * (ns + 1) } else { 0 };
                for v in [&w.x, &w.y, &w.z] {
                    assert_eq!(v.len(), n);
                }
                wake_nodes += n;
                assert_eq!(w.section().x.len(), rows);
                // Row 0 is the trailing-edge rings' aft leg: behind the trailing edge.
                if rows > 0 {
                    assert!(w.x[0] > body.x[nc * (ns + 1)]);
                    assert_eq!(&w.y[..=ns], &span[..]);
                }
            }
            "/loads" => {
                let l: Loads = serde_json::from_value(m).unwrap();
                for v in [&l.sc, &l.dp, &l.gamma, &l.fx, &l.fz] {
                    assert_eq!(v.len(), nc);
                }
                assert_eq!((l.ring_dp.len(), l.ring_gamma.len()), (rings, rings));
                // The body message of the same step came first.
                assert_eq!(body.step, step);
                let node = |i: usize| {
                    let k = i * (ns + 1);
                    (body.x[k], body.z[k])
                };
                let scale: f64 = l.fx.iter().chain(&l.fz).map(|f| f.abs()).sum::<f64>();
                for i in 0..nc {
                    let ((x0, z0), (x1, z1)) = (node(i), node(i + 1));
                    let dl = (x1 - x0).hypot(z1 - z0);
                    let (nx, nz) = (body.nx[i * ns], body.nz[i * ns]);
                    assert!(close(l.fx[i], l.dp[i] * dl * nx, 1e-12, scale));
                    assert!(close(l.fz[i], l.dp[i] * dl * nz, 1e-12, scale));
                    // The strip's dp is its rings' pressure jump over the whole span.
                    let across: f64 = (0..ns)
                        .map(|j| 2.0 * l.ring_dp[i * ns + j] * (span[j + 1] - span[j]))
                        .sum();
                    assert!(close(
                        l.dp[i],
                        across,
                        1e-12,
                        l.dp.iter().map(|d| d.abs()).sum()
                    ));
                }
                let ((x0, z0), (x1, z1)) = (node(0), node(1));
                let d = (x1 - x0).hypot(z1 - z0);
                let (tx, tz) = ((x1 - x0) / d, (z1 - z0) / d);
                let lift = l.fz.iter().sum::<f64>() - l.suction * tz;
                let thrust = -(l.fx.iter().sum::<f64>() - l.suction * tx);
                let scale = scale + l.suction;
                assert!(close(lift, l.lift, 1e-12, scale), "{lift} {}", l.lift);
                assert!(
                    close(thrust, l.thrust, 1e-12, scale),
                    "{thrust} {}",
                    l.thrust
                );
            }
            _ => {}
        }
    }
    assert_eq!(wake_steps, (1..=25).step_by(5).collect::<Vec<_>>());
    // The export reads the first wake (no rings yet, its node arrays left out) as empty.
    let csv = dir.path().join("wake.csv");
    common::undulate_ok(&[
        "export",
        file("json").to_str().unwrap(),
        "--topic",
        "/wake:x,y,z",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    assert_eq!(rows, wake_nodes);
}

/// The last period's mean thrust of `swimmer3d-tapered`'s outline with Table 4.1's small wave
/// (frozen wake, no recoil) from the pressure jump and the suctions, and from the fluid
/// impulse, at N_X x N_Y rings and `per` steps a period.
fn tapered_small_wave_thrust(n_x: usize, n_y: usize, per: usize) -> (f64, f64) {
    let sets = [
        "motion.A=0.005".to_string(),
        "motion.B=0.012".to_string(),
        "recoil.enabled=false".to_string(),
        "wake.rollup=false".to_string(),
        format!("body.N={n_x}"),
        format!("flow.n_span={n_y}"),
        format!("time.steps_per_period={per}"),
    ];
    let case = Case::load("swimmer3d-tapered", &sets).unwrap();
    let mut sim = Simulation::new(&case).unwrap();
    let recs: Vec<_> = (0..sim.steps).map(|_| sim.advance().unwrap()).collect();
    let last = &recs[recs.len() - per..];
    let mean = |f: fn(&Loads) -> f64| last.iter().map(|r| f(&r.loads)).sum::<f64>() / per as f64;
    (mean(|l| l.thrust), mean(|l| l.thrust_impulse))
}

/// The side-edge suction of a tapered planform (validation, the fluid impulse as the second
/// method): on `swimmer3d-tapered`'s outline with Table 4.1's small wave the mean thrust from
/// the pressure jump and the suctions is within 2% of the fluid impulse's at the case's
/// 40 x 8 rings and 32 steps a period (+1.30%), and within 0.5% with both doubled (+0.18%).
/// Without the side edges' in-plane force, which the pressure jump cannot carry, 13.8% at
/// 40 x 8; with it on the tip legs alone -0.24% and -1.51%, moving away.
#[test]
fn tapered_thrust_with_side_edge_suction_matches_the_impulse() {
    for (n_x, n_y, per, tol) in [(40, 8, 32, 0.02), (80, 16, 64, 0.005)] {
        let (pressure, impulse) = tapered_small_wave_thrust(n_x, n_y, per);
        let gap = pressure / impulse - 1.0;
        println!(
            "swimmer3d-tapered outline, Table 4.1's wave, {n_x} x {n_y}, {per} steps a period: \
             mean thrust {pressure:.5e}, impulse {impulse:.5e} ({:+.2}%)",
            100.0 * gap
        );
        assert!(gap.abs() < tol, "{n_x} x {n_y}: {pressure} vs {impulse}");
    }
}

/// `swimmer3d-tapered` (a fish-like tabulated outline, Table 4.2's large-amplitude wave, free
/// wake, recoil from t = T) for two periods: every recorded number is finite, and after t_r
/// the lateral-force and moment residuals are below 1e-9 of the peak force every step, as
/// on the rectangle (criterion 14).
#[test]
fn tapered_swimmer_runs_with_free_wake_and_recoil() {
    let case = Case::load("swimmer3d-tapered", &["time.periods=2".to_string()]).unwrap();
    let start = std::time::Instant::now();
    let mut sim = Simulation::new(&case).unwrap();
    let mut recs = Vec::new();
    for _ in 0..sim.steps {
        recs.push(sim.advance().unwrap());
    }
    let finite = recs.iter().all(|r| {
        let l = &r.loads;
        [l.lift, l.thrust, l.moment, r.recoil.r_z, r.recoil.theta]
            .iter()
            .chain(&l.ring_dp)
            .chain(&l.ring_gamma)
            .all(|v| v.is_finite())
    });
    let peak = recs
        .iter()
        .map(|r| r.loads.lift.abs().max(r.loads.thrust.abs()))
        .fold(0.0, f64::max);
    let active = recs.iter().filter(|r| r.recoil.active).count();
    let worst = (recs.iter().filter(|r| r.recoil.active))
        .map(|r| {
            r.recoil
                .residual_z
                .abs()
                .max(r.recoil.residual_moment.abs())
        })
        .fold(0.0, f64::max);
    let theta = recs
        .iter()
        .map(|r| r.recoil.theta.abs())
        .fold(0.0, f64::max);
    println!(
        "swimmer3d-tapered: {} steps in {:.1} s, {active} with recoil, largest residual {:.1e} of \
         the peak force {peak:.3e}, |Theta| up to {theta:.2e}",
        recs.len(),
        start.elapsed().as_secs_f64(),
        worst / peak
    );
    assert!(finite, "a non-finite load or recoil");
    assert!(active >= 30 && theta > 0.0);
    assert!(worst < 1e-9 * peak, "{worst} vs peak {peak}");
}

/// Thrust from the pressure jump with the suction and from the fluid impulse (-dI/dt, the
/// momentum check) at every step of a case, and the last step's ring strengths.
fn forces_two_ways(name: &str, overrides: &[&str]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let case = Case::load(name, &overrides).unwrap();
    let mut sim = Simulation::new(&case).unwrap();
    let (mut pressure, mut impulse, mut rings) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..sim.steps {
        let rec = sim.advance().unwrap();
        pressure.push(rec.loads.thrust);
        impulse.push(rec.loads.thrust_impulse);
        rings = rec.loads.ring_gamma;
    }
    (pressure, impulse, rings)
}

fn last_quarter_mean(v: &[f64]) -> f64 {
    let tail = &v[3 * v.len() / 4..];
    tail.iter().sum::<f64>() / tail.len() as f64
}

/// Trefftz-plane induced drag (rho = U = 1) of the spanload `te` on `n` uniform strips of the
/// half span l_Y with its mirror image: trailing vortices at the strip edges, downwash at the
/// strip centres.
fn trefftz_drag(te: &[f64], l_y: f64) -> f64 {
    let n = te.len();
    let dy = l_y / n as f64;
    let gamma = |j: isize| -> f64 {
        let k = if j < 0 { -j - 1 } else { j };
        te.get(k as usize).copied().unwrap_or(0.0)
    };
    let strips = -(n as isize)..n as isize;
    let edges = -(n as isize)..=n as isize;
    -0.5 * strips
        .clone()
        .map(|j| {
            let y = (j as f64 + 0.5) * dy;
            let w: f64 = edges
                .clone()
                .map(|k| (gamma(k - 1) - gamma(k)) / (2.0 * PI * (y - k as f64 * dy)))
                .sum();
            gamma(j) * w * dy
        })
        .sum::<f64>()
}

/// `impulsive3d` with a frozen wake (issue 11): the frozen rings do not move with the flow,
/// so the impulse check counts the force that holds them (its flux). Its drag is then the
/// Trefftz-plane drag of the trailing-edge spanload within 1% (without the flux it was zero),
/// a consistency of two far-field forms. The pressure-integrated drag lies 12% above both at
/// these 8 x 8 rings (its first-order discretisation error, 3% at 32 x 32).
#[test]
fn frozen_wake_impulse_drag_is_the_trefftz_drag() {
    let (pressure, impulse, rings) = forces_two_ways("impulsive3d", &["wake.rollup=false"]);
    let (d_p, d_i) = (-last_quarter_mean(&pressure), -last_quarter_mean(&impulse));
    let d_t = trefftz_drag(&rings[rings.len() - 8..], 2.0);
    println!(
        "impulsive3d frozen, last quarter: drag from the pressure {d_p:.6}, the impulse {d_i:.6}, \
         Trefftz {d_t:.6}"
    );
    assert!((d_i / d_t - 1.0).abs() < 0.01, "{d_i} vs {d_t}");
    assert!(d_p > d_t && d_p < 1.15 * d_t, "{d_p} vs {d_t}");
}

/// `impulsive3d` with its wake truncated at 5 chords (issue 11): the rows dropped keep their
/// impulse in the check, so dropping them is no force: after 2 time units the impulse and
/// pressure thrusts stay within 0.01 of each other at every step (0.58 when it was lost).
#[test]
fn truncating_the_wake_is_no_impulse_force() {
    let (pressure, impulse, _) = forces_two_ways("impulsive3d", &["wake.D_T=5"]);
    let worst = (16..pressure.len())
        .map(|k| (impulse[k] - pressure[k]).abs())
        .fold(0.0f64, f64::max);
    println!("impulsive3d with D_T = 5: worst |impulse - pressure| thrust {worst:.5}");
    assert!(worst < 0.01, "{worst}");
}
