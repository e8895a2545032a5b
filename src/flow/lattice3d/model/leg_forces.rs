//! The pressure-integrated force of the lattice against the Kutta-Joukowski sum over its
//! vortex legs (spec criterion 12, last point; Katz & Plotkin 13.12): on a waving slender
//! plate the spanwise flow past the chordwise legs carries the lateral force that the
//! pressure jump's spanwise term (4.35-4.37) gives, so the two agree only if that term is
//! right.

use super::*;
use crate::case::Case;
use crate::flow::panel2d::Panels;

/// The Kutta-Joukowski force on the whole body (both halves): sum over the half body's legs
/// of Gamma_net (V - V_b) ^ l at the leg's midpoint, V the velocity of every bound and wake
/// segment with images, plus the pressure jump's own unsteady load (the rate of the potential
/// jump at each panel's midpoint over the panel, issue 16: the rings' d Gamma / dt times
/// their vector areas, which reach k U dt behind the trailing edge, differ from it by
/// (k U dt - Delta l / 4) d Gamma_TE / dt on the last ring and by the midpoint's
/// Delta l d Gamma_TE / 4, 3.2% of the peak lateral force). So this checks the convective
/// part, the one the spanwise term is in. The legs of
/// the centre plane meet their images (net zero); the tip's carry the outermost ring's
/// strength. The trailing-edge rings' aft legs, k U dt behind the trailing edge,
/// carry the vorticity shed at this step (the ring's strength less the new wake row's), which
/// is free like the rest of the wake: they carry no force, as the pressure jump (4.37) puts
/// none behind the trailing edge. (Loading them too moves the lateral force by 13% of its
/// peak.) `row_vel` is the body's velocity at each node row (the quarter chords, then the
/// trailing-edge leg).
fn kutta_joukowski(model: &LatticeModel, trial: &LatticeTrial, row_vel: &[Vec3]) -> Vec2 {
    let lat = &trial.lattice;
    let (n_x, n_y) = (lat.n_x, lat.n_y());
    let g = |r: usize, c: usize| trial.ring_gamma[r * n_y + c];
    let rings = &lat.rings;
    // (start, end, net strength, body velocity) of every leg on the body off the centre plane.
    let mut legs = Vec::new();
    for (r, &v) in row_vel.iter().enumerate().take(n_x) {
        for c in 0..n_y {
            let ahead = if r > 0 { g(r - 1, c) } else { 0.0 };
            legs.push((rings.node(r, c), rings.node(r, c + 1), g(r, c) - ahead, v));
        }
    }
    for r in 0..n_x {
        for c in 1..=n_y {
            let v = 0.5 * (row_vel[r] + row_vel[r + 1]);
            let gamma = lat.chordwise_strength(&trial.ring_gamma, r, c);
            legs.push((rings.node(r, c), rings.node(r + 1, c), gamma, v));
        }
    }
    let (wake, wake_gamma) = model.trial_wake(trial);
    let mut all = lat.segments(&trial.ring_gamma);
    all.append(&wake.segments(&wake_gamma));
    let mids: Vec<Vec3> = legs.iter().map(|(a, b, _, _)| 0.5 * (a + b)).collect();
    let o = &model.options;
    let v = all.velocities(&o.kernel, &mids, o.span.mirrored);
    let steady: Vec3 = legs
        .iter()
        .zip(&v)
        .map(|((a, b, gamma, vb), q)| *gamma * (q - vb).cross(&(b - a)))
        .sum();
    let unsteady: Vec2 = (0..n_x)
        .map(|i| trial.strips[i].unsteady * lat.dl_x[i])
        .sum();
    o.span.halves() * Vec2::new(steady.x, steady.z) + unsteady
}

/// The worst differences over the second period of `case` (its lattice, no recoil) between
/// the pressure-integrated lateral force and the Kutta-Joukowski leg sum's, and between the
/// pressure-and-suction thrust and the leg sum's, and the peak lateral force.
fn leg_force_differences(case: &Case) -> (f64, f64, f64) {
    let (dt, _) = case.timing().unwrap();
    let mut model = LatticeModel::from_case(case, dt);
    let midline = case.midline();
    let panels = Panels::new(case.body.n, case.body.panelling, case.body.l);
    let per = (case.midline().period().unwrap() / dt).round() as usize;
    let (mut worst_z, mut worst_x, mut peak) = (0.0f64, 0.0f64, 0.0f64);
    for step in 1..=2 * per {
        let samples = BodySamples::new(midline.as_ref(), panels.sample_points(), step as f64 * dt);
        let geom = BodyGeometry::in_frame(&samples, &Frame::swimming(model.options.speed));
        let trial = model.solve(&geom, &model.factor(&geom));
        if step > per {
            let n = geom.n();
            let node_vel = |i: usize| geom.node_motion[i].vel;
            let row_vel: Vec<Vec3> = (0..=n)
                .map(|i| {
                    let v = if i < n {
                        0.75 * node_vel(i) + 0.25 * node_vel(i + 1)
                    } else {
                        1.25 * node_vel(n) - 0.25 * node_vel(n - 1)
                    };
                    at_span(v, 0.0)
                })
                .collect();
            let kj = kutta_joukowski(&model, &trial, &row_vel);
            let lat = &trial.lattice;
            let pressure: Vec2 = (0..lat.n_x)
                .map(|i| trial.strips[i].total() * lat.dl_x[i])
                .sum();
            let with_suction = pressure + trial.suction.force;
            peak = peak.max(pressure.y.abs());
            worst_z = worst_z.max((pressure.y - kj.y).abs());
            worst_x = worst_x.max((with_suction.x - kj.x).abs());
        }
        model.accept(&trial).unwrap();
    }
    (worst_z, worst_x, peak)
}

/// `waving3d-ar02` (60 x 10, U dt = l_X / N_X, frozen wake) through two periods: at every
/// step of the second the lateral force from the pressure jump (4.38-4.39) matches the
/// Kutta-Joukowski leg sum within 1% of its peak, and the thrust of the pressure jump with
/// the suction (4.42) the Kutta-Joukowski thrust (whose leading legs carry the suction)
/// within 1% of the peak lateral force.
///
/// On `swimmer3d-tapered`'s fish-like outline instead (trapezoidal rings, the covariant
/// pressure jump; l_Y' / l_Y reaches 13 at the nose and 10 at the caudal fin) the thrust
/// keeps the 1%, but the lateral force does not: its difference is 3.1% of the peak at
/// N_X = 60 (asserted below 6%; 4.8% with the whole strip load at the quarter chord, before
/// issue 16's placement). It falls only once the trapezoids' shear N_Y l_Y' / (N_X l_Y)
/// drops below about 1 (5.0% at N_X 30 and 2.4% at 120 with the earlier placement).
#[test]
fn pressure_force_matches_the_kutta_joukowski_leg_sum() {
    let rectangle = Case::load("waving3d-ar02", &[]).unwrap();
    let (worst_z, worst_x, peak) = leg_force_differences(&rectangle);
    println!(
        "waving3d-ar02: pressure against Kutta-Joukowski, lateral force {:.2e}, thrust {:.2e} \
         of the peak lateral force {peak:.3e}",
        worst_z / peak,
        worst_x / peak
    );
    assert!(worst_z < 0.01 * peak, "{worst_z} vs {peak}");
    assert!(worst_x < 0.01 * peak, "{worst_x} vs {peak}");
    let mut tapered = rectangle;
    tapered.flow.aspect_ratio = None;
    tapered.flow.span_outline = Case::load("swimmer3d-tapered", &[])
        .unwrap()
        .flow
        .span_outline;
    let (worst_z, worst_x, peak) = leg_force_differences(&tapered);
    println!(
        "waving3d-ar02 on the tapered outline: lateral force {:.2e}, thrust {:.2e} of the \
         peak lateral force {peak:.3e}",
        worst_z / peak,
        worst_x / peak
    );
    assert!(worst_x < 0.01 * peak, "{worst_x} vs {peak}");
    assert!(worst_z < 0.06 * peak, "{worst_z} vs {peak}");
}
