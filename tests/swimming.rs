//! 2D swimming (thesis Chapter 3): the waving plate, the recoil correction and its anchors.

mod runs;

use runs::{run, steps_per_period};
use undulate::case::Case;
use undulate::record::StepRecord;
use undulate::sim::run_collect;

/// k = 0, beta = 1, alpha = 0 (and b = 0, where both descriptions pivot at the nose) turns
/// the waving plate into the pitching and heaving plate; eq 3.2's e^{-i omega t} against eq
/// 2.94's e^{+i omega t} flips the sign of B.
#[test]
fn waving_plate_with_k_zero_is_the_pitching_plate() {
    let common = ["body.N=40", "time.steps_per_period=160", "time.periods=2"];
    let mut wave = common.to_vec();
    wave.extend([
        "motion.kind=\"waving\"",
        "motion.A=0.05",
        "motion.B=0.1",
        "motion.b=0.0",
        "motion.k=0.0",
        "motion.alpha=0.0",
        "motion.beta=1.0",
        "motion.omega=6.283185307179586",
    ]);
    let mut pitch = common.to_vec();
    pitch.extend(["motion.B=-0.1", "motion.b=0.0"]);
    let (_, a) = run("pitch-heave", &pitch);
    let (_, b) = run("pitch-heave", &wave);
    let peak = a.iter().map(|r| r.loads.cl.abs()).fold(0.0, f64::max);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(a, b)| (a.loads.cl - b.loads.cl).abs())
        .fold(0.0, f64::max);
    println!("largest C_L difference {worst:.3e} (peak C_L {peak:.3})");
    assert!(worst < 1e-10 * peak);
}

/// After t_r the lateral-force and moment residuals (body inertia included) vanish to the
/// solver's tolerance: below 1e-9 of the peak hydrodynamic force (moments on force x l).
#[test]
fn recoil_balances_force_and_moment() {
    let (anchors, recs) = undulate::validate::anchors::recoil_balance();
    for a in &anchors {
        println!("{}: {:.2e}", a.name, a.error);
        assert!(a.passed(), "{}", a.name);
    }
    let active: Vec<&StepRecord> = recs.iter().filter(|r| r.recoil.active).collect();
    let case = Case::load("anguilliform-recoil", &[]).unwrap();
    assert!((active[0].t() - case.recoil_start().unwrap()).abs() < 1e-9);
    let evals =
        active.iter().map(|r| r.recoil.evaluations).sum::<u64>() as f64 / active.len() as f64;
    println!("{evals:.1} panel solves per recoil step");
    // Before t_r the motion is the prescribed one and the residuals are not small.
    let peak = recs.iter().map(|r| r.loads.lift.abs()).fold(0.0, f64::max);
    let before = recs.iter().filter(|r| !r.recoil.active);
    assert!(
        before
            .map(|r| r.recoil.residual_z.abs())
            .fold(0.0, f64::max)
            > 1e-3 * peak
    );
}

/// Fig. 3.9: once periodic, the pressure jump does not depend on when recoil was switched on.
/// (With moments about the thesis' fixed X_0 = (-Ut, 0) it did, by 8% of the peak: the
/// drifting body's unbalanced streamwise force had a moment about X_0.)
#[test]
fn switch_on_time_does_not_matter_once_periodic() {
    let (case, a) = run("anguilliform-recoil", &["time.periods=8"]);
    let (_, b) = run(
        "anguilliform-recoil",
        &["time.periods=8", "recoil.t_r_over_T=3.25"],
    );
    let per = steps_per_period(&case);
    for back in [0, per / 3] {
        let (ra, rb) = (&a[a.len() - 1 - back], &b[b.len() - 1 - back]);
        let peak = ra.loads.dp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = ra
            .loads
            .dp
            .iter()
            .zip(&rb.loads.dp)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        println!(
            "t = {:.3}: max dp difference / peak = {:.2e}",
            ra.t(),
            diff / peak
        );
        assert!(diff < 0.01 * peak);
    }
}

/// Amplitude of each node's lateral excursion over the last period, measured across the mean
/// swimming direction in the frame moving with the body's mean velocity (Fig. 3.10).
fn envelope(recs: &[StepRecord]) -> Vec<f64> {
    let n = recs[0].body.x.len();
    let centroid = |r: &StepRecord| {
        let c = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        (c(&r.body.x), c(&r.body.z))
    };
    let (first, last) = (centroid(&recs[0]), centroid(&recs[recs.len() - 1]));
    let span = recs[recs.len() - 1].t() - recs[0].t();
    let v = ((last.0 - first.0) / span, (last.1 - first.1) / span);
    let speed = v.0.hypot(v.1);
    let normal = (-v.1 / speed, v.0 / speed);
    (0..n)
        .map(|i| {
            let zeta = recs.iter().map(|r| {
                let dt = r.t() - recs[0].t();
                (r.body.x[i] - v.0 * dt) * normal.0 + (r.body.z[i] - v.1 * dt) * normal.1
            });
            let (lo, hi) = zeta.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
                (lo.min(z), hi.max(z))
            });
            0.5 * (hi - lo)
        })
        .collect()
}

/// Section 3.5: with recoil the thrust history repeats to 1% between periods 6 and 7, and
/// its mean over period 7 is within the summary's periodicity bound (0.5%) of period 6's:
/// 0.25% with the recoil switched on at t_r = T, 1.5% at the thesis' 1.25T, whose switch-on
/// leaves a mean yaw that decays by 0.8 a period (issue 16's note).
#[test]
fn saithe_recoil_thrust_is_periodic() {
    let (case, recs) = run("saithe-2d", &[]);
    let per = steps_per_period(&case);
    let thrust: Vec<f64> = recs.iter().map(|r| r.loads.thrust).collect();
    let (p6, p7) = (&thrust[5 * per..6 * per], &thrust[6 * per..7 * per]);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let change = undulate::summary::relative_change(mean(p7), mean(p6));
    println!(
        "mean thrust, period 6 to 7: {:.6} to {:.6} ({:+.2}%)",
        mean(p6),
        mean(p7),
        100.0 * change
    );
    assert!(change.abs() < undulate::summary::PERIODIC_CHANGE);
    let peak = p7.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = p6
        .iter()
        .zip(p7)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "thrust, period 7 against period 6: max difference / peak = {:.2e}",
        diff / peak
    );
    assert!(diff < 0.01 * peak);
}

/// Section 3.5 (Fig. 3.10): with recoil the envelope's minimum moves from the nose to behind
/// it.
#[test]
fn saithe_recoil_moves_the_envelope_minimum() {
    let (case, recs) = run("saithe-2d", &["time.periods=4"]);
    let (_, plain) = run("saithe-2d", &["recoil.enabled=false", "time.periods=2"]);
    let per = steps_per_period(&case);
    let s = &recs[0].body.s;
    let argmin = |e: &[f64]| (0..e.len()).min_by(|&a, &b| e[a].total_cmp(&e[b])).unwrap();
    let (with, without) = (
        envelope(&recs[recs.len() - per..]),
        envelope(&plain[plain.len() - per..]),
    );
    let (i_with, i_without) = (argmin(&with), argmin(&without));
    println!(
        "envelope minimum: s = {:.3} (amplitude {:.4}) with recoil, s = {:.3} ({:.4}) without; nose {:.4}, tail {:.4}",
        s[i_with],
        with[i_with],
        s[i_without],
        without[i_without],
        with[0],
        with[with.len() - 1]
    );
    assert_eq!(i_without, 0);
    assert!(s[i_with] > 0.05 && with[i_with] < with[0]);
}

fn mean_thrust(set: &[&str]) -> f64 {
    let (case, recs) = run("waving-small", set);
    let per = steps_per_period(&case);
    recs[recs.len() - per..]
        .iter()
        .map(|r| r.loads.ct)
        .sum::<f64>()
        / per as f64
}

/// Section 3.4, Fig. 3.5: the small-amplitude waving plate's mean thrust converges as N and
/// T/dt grow together and as N grows (successive differences shrink: 4.8e-5, then 1.4e-5 at
/// N = 50, 100, 200 on the cosine panels). At the default N = 100 alone, T/dt from 100 to
/// 400 moves it by 0.1%, in steps that do not shrink (0.03%, 0.07%; 0.09% to 800): the
/// shed vortex's distance U dt against the small trailing-edge panel (25 to 6 times it) is
/// an error the shedding model leaves (issue 16's note), so that leg is bounded, at 0.25%.
#[test]
fn waving_plate_mean_thrust_converges() {
    let by_n: Vec<f64> = [50, 100, 200]
        .iter()
        .map(|n| mean_thrust(&[&format!("body.N={n}")]))
        .collect();
    let jointly: Vec<f64> = [(50, 100), (100, 200), (200, 400)]
        .iter()
        .map(|(n, k)| {
            mean_thrust(&[
                &format!("body.N={n}"),
                &format!("time.steps_per_period={k}"),
            ])
        })
        .collect();
    let by_dt: Vec<f64> = [100, 200, 400]
        .iter()
        .map(|k| mean_thrust(&[&format!("time.steps_per_period={k}")]))
        .collect();
    println!("mean C_T, N = 50, 100, 200 (T/dt = 200): {by_n:.6?}");
    println!("mean C_T, (N, T/dt) = (50, 100), (100, 200), (200, 400): {jointly:.6?}");
    println!("mean C_T, T/dt = 100, 200, 400 (N = 100): {by_dt:.6?}");
    for c in [&by_n, &jointly] {
        assert!(
            (c[2] - c[1]).abs() < (c[1] - c[0]).abs(),
            "not converging: {c:?}"
        );
    }
    let spread = (by_dt[2] - by_dt[0]).abs() / by_dt[1];
    assert!(spread < 2.5e-3, "T/dt moves the thrust by {spread:.2e}");
}

/// Measured kinematics: the saithe wave given as amplitude and phase tables (21 points)
/// gives the analytic wave's lift history back, and a tabulated uniform mass distribution
/// gives the uniform M_b's recoil.
#[test]
fn tabulated_wave_and_mass_reproduce_the_analytic_ones() {
    use std::f64::consts::PI;
    let s: Vec<f64> = (0..=20).map(|i| i as f64 / 20.0).collect();
    // Eq 3.2 with A = 0.05, B = 0.12, b = 0: E(s) = (0.05 - 0.12 i s) e^{2 pi i s}.
    let amplitude: Vec<f64> = s.iter().map(|s| 0.05f64.hypot(0.12 * s)).collect();
    let phase: Vec<f64> = s
        .iter()
        .map(|s| 2.0 * PI * s - (0.12 * s).atan2(0.05))
        .collect();
    let list = |v: &[f64]| {
        format!(
            "[{}]",
            v.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(",")
        )
    };
    let common = ["time.periods=2", "body.N=60", "recoil.t_r_over_T=1.0"];
    // The saithe case with its [motion] replaced by the table, its mass by a uniform table.
    let base = undulate::case::builtin("saithe-2d").unwrap();
    let (start, end) = (base.find("[motion]").unwrap(), base.find("[time]").unwrap());
    let text = format!(
        "{}[motion]\nkind = \"waving-table\"\nomega = 7.853981633974483\ns = {}\namplitude = {}\nphase = {}\n\n{}",
        &base[..start].replace(
            "M_b = 0.065",
            "mass_table = { s = [0.0, 1.0], m_b = [0.065, 0.065] }"
        ),
        list(&s),
        list(&amplitude),
        list(&phase),
        &base[end..]
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("table.toml");
    std::fs::write(&file, text).unwrap();
    let set: Vec<String> = common.iter().map(|s| s.to_string()).collect();
    let case = Case::load(file.to_str().unwrap(), &set).unwrap();
    assert!(case.body.mass_table.is_some());
    let tab = run_collect(&case).unwrap();
    let (_, analytic) = run("saithe-2d", &common);
    let peak = analytic
        .iter()
        .map(|r| r.loads.lift.abs())
        .fold(0.0, f64::max);
    let worst = tab
        .iter()
        .zip(&analytic)
        .map(|(a, b)| (a.loads.lift - b.loads.lift).abs())
        .fold(0.0, f64::max);
    let worst_r = tab
        .iter()
        .zip(&analytic)
        .map(|(a, b)| (a.recoil.r_z - b.recoil.r_z).abs())
        .fold(0.0, f64::max);
    println!(
        "tabulated against analytic: lift {:.2e} of peak, R {worst_r:.2e}",
        worst / peak
    );
    assert!(worst < 1e-3 * peak && worst_r < 1e-4);
}

/// A massless heaving plate with the recoil on (2D and the AR 8 lattice): no mass and no
/// external force, so the fluid's impulse must stay at its initial zero, and the only solution
/// is the plate holding still in the lab, the recoil cancelling the heave (R = H - h) and no
/// circulation bound or shed. Its lab velocity is zero to the solver's tolerance; its
/// position drifts by what differencing R against the analytic heave leaves: second order,
/// 0.42 (omega dt)^2 H at both 200 and 25 steps a period.
/// (The residual scale was the last step's force, which on this body tends to 0: the solver
/// then stalled, at step 2 in 2D and step 40 on the lattice.)
#[test]
fn a_massless_heaving_plate_with_recoil_holds_still() {
    for (name, set) in [
        ("heave-garrick", &["time.periods=2"][..]),
        ("heave-ar8", &[][..]),
    ] {
        let mut set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        set.push("recoil.enabled=true".into());
        let case = Case::load(name, &set).unwrap();
        let recs = run_collect(&case).unwrap();
        let h0 = 0.05;
        let largest = |f: fn(&StepRecord) -> &[f64]| {
            recs.iter()
                .flat_map(|r| f(r).iter().map(|v| v.abs()))
                .fold(0.0, f64::max)
        };
        let speed = largest(|r| &r.body.w);
        let bound = largest(|r| &r.loads.gamma);
        let shed = largest(|r| &r.wake.gamma);
        let moved = recs
            .iter()
            .flat_map(|r| r.body.z.iter().map(|z| (z - h0).abs()))
            .fold(0.0, f64::max);
        let reach = recs.iter().map(|r| r.recoil.r_z.abs()).fold(0.0, f64::max);
        let omega_dt = 2.0 * std::f64::consts::PI / steps_per_period(&case) as f64;
        let drift = moved / (h0 * omega_dt.powi(2));
        println!(
            "{name}: {} steps; lab velocity up to {speed:.1e}, |Gamma| up to {bound:.1e} bound and {shed:.1e} shed; the plate drifted {moved:.1e} = {drift:.3} (omega dt)^2 H (R up to {reach:.4})",
            recs.len()
        );
        assert!(recs.iter().all(|r| r.recoil.active));
        assert!(reach > 1.9 * h0, "{name}: R reaches {reach}");
        assert!(speed < 1e-9 && bound < 1e-9 && shed < 1e-9, "{name}");
        assert!(drift < 0.5, "{name}: drifted {moved:e}");
    }
}
