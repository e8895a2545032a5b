//! The boundary layer coupled to the panel method (thesis Sections 5.3.3-5.6): the oscillating
//! plate through the whole pipeline, the eel's skin friction, and the full recoil.

mod runs;

use runs::{assert_thrust_converged, run, steps_per_period, thrust_means};
use std::f64::consts::PI;
use undulate::boundary_layer::keller::BoundaryLayer;
use undulate::record::{Drag, StepRecord};

fn drag(r: &StepRecord) -> &Drag {
    r.drag.as_ref().expect("the boundary layer has started")
}

fn max_abs<'a>(v: impl IntoIterator<Item = &'a f64>) -> f64 {
    v.into_iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// The plate at zero incidence in U (1 + B cos wt) carries no circulation, so the panel
/// method's outer velocity is U(t) on both sides: the coupled run's wall shear must be the
/// stand-alone layer's driven by U(t) on the same grid and steps, and the same on both sides.
#[test]
fn oscillating_plate_through_the_panel_method_is_the_standalone_layer() {
    let (case, recs) = run("oscillating-bl", &["motion.B=0.01", "time.periods=1.5"]);
    let (dt, _) = case.timing().unwrap();
    let cfg = case.boundary_layer.clone().unwrap();
    let omega = 12.0;
    let u = |t: f64| 1.0 + 0.01 * (omega * t).cos();
    let first = recs.iter().position(|r| r.drag.is_some()).unwrap();
    let t_start = recs[first - 1].t();
    assert!(
        (t_start - 0.25 * 2.0 * PI / omega).abs() < 1e-12,
        "{t_start}"
    );
    let n = cfg.stations;
    let mut bl = BoundaryLayer::blasius_start(cfg.grid(), &vec![u(t_start); n], cfg.scheme);
    let mut worst: f64 = 0.0;
    for r in &recs[first..] {
        bl.advance(&vec![u(r.t()); n], Some(dt), r.t()).unwrap();
        let d = drag(r);
        for (i, e) in bl.wall_shear().iter().enumerate() {
            worst = worst
                .max((d.e_upper[i] - e).abs())
                .max((d.e_lower[i] - e).abs());
        }
        assert!(!d.backflow, "step {}", r.step());
    }
    println!("largest wall-shear difference from the stand-alone layer: {worst:.2e}");
    assert!(worst < 1e-9, "{worst}");
}

/// The same case at B = 0.1 reports backflow (negative wall shear) near omega s = 12 during
/// part of the period, as the thesis found (Fig. 5.3a), without failing.
#[test]
fn oscillating_plate_reports_backflow_at_large_amplitude() {
    let (_, recs) = run("oscillating-bl", &["time.periods=2"]);
    let with: Vec<&Drag> = recs.iter().filter_map(|r| r.drag.as_ref()).collect();
    let flagged: Vec<&&Drag> = with.iter().filter(|d| d.backflow).collect();
    let stations: Vec<f64> = flagged
        .iter()
        .flat_map(|d| d.s.iter().zip(&d.backflow_upper).filter(|(_, b)| **b))
        .map(|(s, _)| *s)
        .collect();
    let first = stations.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "backflow in {} of {} steps, from omega s = {:.2}",
        flagged.len(),
        with.len(),
        12.0 * first
    );
    assert!(!flagged.is_empty() && flagged.len() < with.len() / 2);
    assert!(
        12.0 * first > 6.0,
        "backflow only at large omega s: {first}"
    );
    // Flags agree with the wall shear they report.
    for d in &with {
        for (e, b) in d.e_upper.iter().zip(&d.backflow_upper) {
            assert!(*e >= 0.0 || *b);
        }
    }
}

/// Section 5.5, no recoil: the mean skin friction over the last period within a factor of 3
/// of the two-sided Blasius drag of the straight plate, 1.328 / sqrt(Re), and the two sides'
/// drag equal up to a half-period shift (Fig. 5.7).
#[test]
fn eel_drag_is_blasius_order_and_the_sides_alternate() {
    let (case, recs) = run("eel", &[]);
    let n = steps_per_period(&case);
    let last = &recs[recs.len() - n..];
    let re = case.boundary_layer.as_ref().unwrap().re;
    let blasius = 1.328 / re.sqrt();
    let mean = |f: &dyn Fn(&StepRecord) -> f64| last.iter().map(f).sum::<f64>() / n as f64;
    let drag_total = mean(&|r| drag(r).total);
    let drag_x = mean(&|r| r.loads.drag_x);
    let thrust_less_inertia = mean(&|r| r.loads.thrust + r.loads.inertia_x);
    println!(
        "mean drag {drag_total:.5} ({:.2} x Blasius {blasius:.5}), streamwise {drag_x:.5}; \
         thrust - inertia {thrust_less_inertia:.5} ({:+.1}% from the drag)",
        drag_total / blasius,
        100.0 * (thrust_less_inertia / drag_x - 1.0)
    );
    assert!(drag_total > blasius / 3.0 && drag_total < 3.0 * blasius);
    // D+(s, t) against D-(s, t + T/2) over the last period's first half.
    let peak = last
        .iter()
        .map(|r| max_abs(&drag(r).upper).max(max_abs(&drag(r).lower)))
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for k in 0..n / 2 {
        let (a, b) = (drag(&last[k]), drag(&last[k + n / 2]));
        for (x, y) in a.upper.iter().zip(&b.lower) {
            worst = worst.max((x - y).abs());
        }
    }
    println!(
        "D+(t) vs D-(t + T/2): {:.2}% of the peak",
        100.0 * worst / peak
    );
    assert!(worst < 0.02 * peak);
    let steps = recs.iter().filter(|r| r.drag.is_some()).count();
    let flagged: usize = recs
        .iter()
        .filter_map(|r| r.drag.as_ref())
        .map(|d| {
            d.backflow_upper
                .iter()
                .chain(&d.backflow_lower)
                .filter(|b| **b)
                .count()
        })
        .sum();
    println!(
        "backflow: {flagged} of {} station-steps",
        steps * 2 * drag(&recs[recs.len() - 1]).s.len()
    );
}

/// Section 5.6: with the full recoil the streamwise, lateral and moment residuals vanish to
/// solver tolerance every step, the mean thrust minus drag over a period is near zero (Fig.
/// 5.11) and R_X stays small against the body length (Fig. 5.10).
#[test]
fn eel_full_recoil_balances_momentum() {
    let (case, recs) = run("eel-recoil", &["time.periods=5"]);
    let n = steps_per_period(&case);
    let peak = recs
        .iter()
        .map(|r| r.loads.thrust.hypot(r.loads.lift))
        .fold(0.0, f64::max);
    let active: Vec<&StepRecord> = recs.iter().filter(|r| r.recoil.active).collect();
    assert!(active.len() >= 3 * n);
    let worst =
        |f: &dyn Fn(&StepRecord) -> f64| active.iter().map(|r| f(r).abs()).fold(0.0, f64::max);
    let (x, z, m) = (
        worst(&|r| r.recoil.residual_x),
        worst(&|r| r.recoil.residual_z),
        worst(&|r| r.recoil.residual_moment / case.body.l),
    );
    println!(
        "residuals / peak force: X {:.1e}, Z {:.1e}, moment {:.1e}",
        x / peak,
        z / peak,
        m / peak
    );
    assert!(x < 1e-9 * peak && z < 1e-9 * peak && m < 1e-9 * peak);
    let last = &recs[recs.len() - n..];
    let net = last
        .iter()
        .map(|r| r.loads.thrust - r.loads.drag_x)
        .sum::<f64>()
        / n as f64;
    let mean_drag = last.iter().map(|r| r.loads.drag_x).sum::<f64>() / n as f64;
    let r_x = active
        .iter()
        .map(|r| r.recoil.r_x.abs())
        .fold(0.0, f64::max);
    let speed_change = active
        .iter()
        .map(|r| r.recoil.r_x_dot.abs())
        .fold(0.0, f64::max);
    println!(
        "mean thrust - drag {net:.2e} (drag {mean_drag:.5}); max |R_X| {r_x:.4} l, \
         max |dR_X/dt| {speed_change:.4} U"
    );
    assert!(net.abs() < 0.01 * mean_drag);
    assert!(r_x < 0.05 * case.body.l && speed_change < 0.05 * case.speed());
}

/// Convergence of the eel's mean skin friction and inviscid thrust over the third period,
/// refining panels and time step together (N = T/dt = 50, 100, 200): both converge (the
/// successive changes fall by more than 1.5 each time, or are both below 0.2%: on the cosine
/// panels the drag changes by 0.06% and 0.00%, the thrust by 2.9% and 1.0%), the drag to a
/// few tenths of a per cent.
#[test]
fn eel_drag_and_thrust_converge_in_panels_and_time_step() {
    let means: Vec<(f64, f64)> = [50, 100, 200]
        .iter()
        .map(|&n| {
            let (n_set, t_set) = (format!("body.N={n}"), format!("time.steps_per_period={n}"));
            let (_, recs) = run("eel", &[&n_set, &t_set, "time.periods=3"]);
            let last = &recs[recs.len() - n..];
            let mean = |f: &dyn Fn(&StepRecord) -> f64| last.iter().map(f).sum::<f64>() / n as f64;
            (mean(&|r| drag(r).total), mean(&|r| r.loads.thrust))
        })
        .collect();
    println!("(mean drag, mean thrust) at N = T/dt = 50, 100, 200: {means:.6?}");
    for pick in [|m: &(f64, f64)| m.0, |m: &(f64, f64)| m.1] {
        let v: Vec<f64> = means.iter().map(pick).collect();
        let (d1, d2) = ((v[1] - v[0]).abs(), (v[2] - v[1]).abs());
        assert!(d1 > 1.5 * d2 || d1.max(d2) < 2e-3 * v[2], "{v:?}");
    }
    assert!((means[2].0 - means[1].0).abs() < 0.01 * means[2].0);
}

/// Issue 16 on `eel-recoil` (cosine panels, the full recoil and the boundary layer): refining
/// N = T/dt = 50, 100, 200, the last period's mean thrust from the pressure jump and suction
/// (1.03397e-2, 1.03168e-2, 1.03088e-2) and from the fluid impulse (1.01554e-2, 1.02625e-2,
/// 1.02894e-2) both converge (successive changes fall 2.9 and 4.0 times), their Richardson
/// extrapolations agree within 0.5% (1.0305e-2 and 1.0298e-2), the default N = T/dt = 100 is
/// within 1% of each (+0.12%, -0.35%) and the two figures within 2% of each other there
/// (0.53%). On uniform panels the pressure thrust was +2.1% above that limit at the default,
/// order 0.8: 1.06432e-2, 1.05164e-2, 1.04443e-2, 1.03990e-2 to N = 400.
#[test]
fn eel_recoil_thrust_is_converged_at_the_default() {
    let grid = [(50, 50), (100, 100), (200, 200)];
    assert_thrust_converged("eel-recoil", &thrust_means("eel-recoil", &grid, &[]), 1);
}
