//! Tabulated planforms (spec section 1): the constant outline against the rectangle, slender
//! deltas against Jones' slender-wing theory, and the steady lift slope's convergence on a
//! tapered planform.

use super::*;
use crate::flow::lattice3d::planform::{Outline, Taper};

/// The half span of `points` [s, l_Y] resolved on n_x uniform panels of a unit body, its
/// strips fractions of it.
fn tapered(n_y: usize, n_x: usize, panelling: SpanPanelling, points: &[[f64; 2]]) -> Span {
    let outline = Outline {
        s: points.iter().map(|p| p[0]).collect(),
        l_y: points.iter().map(|p| p[1]).collect(),
    };
    let panels = Panels::new(n_x, Panelling::Uniform, 1.0);
    Span::half(n_y, panelling, 1.0).with_taper(Taper::new(outline, &panels))
}

/// Relative differences of two trials' ring strengths (on the largest) and total forces.
fn difference(a: &LatticeTrial, b: &LatticeTrial) -> (f64, f64) {
    let scale = a.ring_gamma.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    let gamma = (a.ring_gamma.iter().zip(&b.ring_gamma))
        .map(|(x, y)| (x - y).abs() / scale)
        .fold(0.0, f64::max);
    let (fa, fb) = (total_force(a), total_force(b));
    (gamma, (fa - fb).norm() / fa.norm())
}

/// Consistency: a constant outline l_Y = 1.25 is the rectangle of AR 2.5 (the covariant
/// pressure jump reduces to 4.35). Steady at alpha = 5 deg, then 12 steps of a heaving and
/// pitching plate with a free wake: ring strengths and total forces to 1e-12.
#[test]
fn constant_outline_equals_the_rectangle() {
    let (n_x, n_y, l_y) = (8, 6, 1.25);
    let rect = Span::half(n_y, SpanPanelling::Sine, l_y);
    let flat = tapered(
        n_y,
        n_x,
        SpanPanelling::Sine,
        &[[0.0, l_y], [0.4, l_y], [1.0, l_y]],
    );
    let alpha = 5f64.to_radians();
    let (sr, _) = steady_plate(rect.clone(), n_x, alpha);
    let (sf, _) = steady_plate(flat.clone(), n_x, alpha);
    let (mut gamma, mut force) = difference(&sr, &sf);
    let mid = PitchHeave {
        length: 1.0,
        heave: 0.1,
        pitch: 0.2,
        axis: 0.3,
        omega: 4.0,
    };
    let dt = 1.0 / n_x as f64;
    let mut mr = LatticeModel::new(options(rect, false, true), dt);
    let mut mf = LatticeModel::new(options(flat, false, true), dt);
    for k in 1..=12 {
        let geom = stations(&mid, n_x, k as f64 * dt, &Frame::swimming(1.0));
        let tr = mr.solve(&geom, &mr.factor(&geom));
        let tf = mf.solve(&geom, &mf.factor(&geom));
        let (g, f) = difference(&tr, &tf);
        (gamma, force) = (gamma.max(g), force.max(f));
        mr.accept(&tr).unwrap();
        mf.accept(&tf).unwrap();
    }
    println!("constant outline against the rectangle: Gamma {gamma:.1e}, force {force:.1e}");
    assert!(gamma < 1e-12 && force < 1e-12, "{gamma} {force}");
}

/// The steady lift slope on the planform's area 2 int l_Y ds ([`steady_plate`] divides by
/// the span's mean width, the area over l = 1), sine strips, with the aspect ratio
/// (2 l_Y(l))^2 / area and the pressure-integrated normal force's relative difference from
/// the Kutta-Joukowski force of the trailing-edge legs, U cos(alpha) sum Gamma_TE Delta y_TE.
fn lift_slope(points: &[[f64; 2]], n_x: usize, n_y: usize) -> (f64, f64, f64) {
    let span = tapered(n_y, n_x, SpanPanelling::Sine, points);
    let area = span.width();
    let tip = 2.0 * points[points.len() - 1][1];
    let alpha = 1e-3;
    let (trial, cl) = steady_plate(span, n_x, alpha);
    let lat = &trial.lattice;
    let te = lat.te_gamma(&trial.ring_gamma);
    let h = lat.span.row_scale(n_x);
    let kj = 2.0 * alpha.cos() * (0..n_y).map(|j| te[j] * lat.span.dl(j) * h).sum::<f64>();
    let n = lat.station_normal[0];
    let normal_force: f64 = (0..n_x)
        .map(|i| trial.strips[i].total().dot(&Vec2::new(n.x, n.z)) * lat.dl_x[i])
        .sum();
    (cl / alpha, tip * tip / area, normal_force / kj - 1.0)
}

/// The lift slope at N_X x N_Y = 32 x 4, 64 x 8 and 128 x 16 (sine strips; the chordwise
/// panels 8 times finer than the strips, since the trapezoids' shear, N_Y l_Y' / (N_X l_Y),
/// must stay small), the ratio of successive changes and the first-order extrapolation
/// 2 X(128 x 16) - X(64 x 8). The pressure-integrated force tends to the trailing edge's
/// Kutta-Joukowski force at first order in N_X (the strip widths are the panels' means).
fn converged_slope(name: &str, points: &[[f64; 2]]) -> (f64, f64, f64) {
    let mut x = Vec::new();
    let mut ar = 0.0;
    for (n_x, n_y) in [(32, 4), (64, 8), (128, 16)] {
        let (slope, a, kj) = lift_slope(points, n_x, n_y);
        println!(
            "{name} (AR {a:.4}) {n_x} x {n_y}: C_L_alpha {slope:.5}; pressure vs KJ {kj:+.1e}"
        );
        assert!(kj.abs() < 0.3 / n_x as f64, "{name} {n_x} x {n_y}: {kj}");
        x.push(slope);
        ar = a;
    }
    let ratio = (x[0] - x[1]) / (x[1] - x[2]);
    let extrapolated = 2.0 * x[2] - x[1];
    println!("{name}: ratio of changes {ratio:.3}, extrapolated {extrapolated:.5}");
    (extrapolated, ratio, ar)
}

/// Validation against PteraSoftware 5.1.0's steady horseshoe lattice (standard strips at
/// constant y, an independent code; bench/ptera_steady_tapered.py) on the same planform,
/// l_Y from 0.5 at the nose to 1 at the trailing edge (AR 8/3): its 8 x 8, 16 x 16, 32 x 32
/// half-span values 2.83880, 2.82255, 2.81873 extrapolate (first order) to 2.8149. The
/// lattice converges at first order and its extrapolation lands within 1.5% of that.
#[test]
fn tapered_lift_slope_converges_to_pterasoftware() {
    let ptera = 2.0 * 2.81873 - 2.82255;
    let (x, ratio, _) = converged_slope("taper 0.5-1", &[[0.0, 0.5], [1.0, 1.0]]);
    let err = x / ptera - 1.0;
    println!(
        "taper 0.5-1: extrapolated {x:.5} against PteraSoftware {ptera:.4}: {:+.2}%",
        100.0 * err
    );
    assert!((1.5..2.5).contains(&ratio), "{ratio}");
    assert!(err.abs() < 0.015, "{x} vs {ptera}");
}

/// Validation: slender deltas (the apex cut at a tenth of the trailing edge's half span, AR
/// 0.18 and 0.36) against PteraSoftware 5.1.0 on the same planforms (bench/
/// ptera_steady_tapered.py, its 16 x 16 and 32 x 32 half-span values extrapolated at first
/// order), within 3%, and the thinner against Jones' slender-wing theory C_L_alpha = pi AR / 2
/// (the AR -> 0 limit for any planform whose span grows to the trailing edge; lifting-surface
/// values lie below it, PteraSoftware by 1.9% and 6.3% here) within 5%.
#[test]
fn slender_deltas_match_pterasoftware_and_jones() {
    for (b, ptera_16, ptera_32) in [(0.05, 0.28240, 0.28123), (0.1, 0.53742, 0.53627)] {
        let ptera = 2.0 * ptera_32 - ptera_16;
        let (x, _, ar) = converged_slope("delta", &[[0.0, 0.1 * b], [1.0, b]]);
        let jones = 0.5 * PI * ar;
        println!(
            "delta AR {ar:.4}: extrapolated {x:.5}, PteraSoftware {ptera:.5} ({:+.2}%), Jones \
             {jones:.5} ({:+.2}%)",
            100.0 * (x / ptera - 1.0),
            100.0 * (x / jones - 1.0)
        );
        assert!((x / ptera - 1.0).abs() < 0.03, "AR {ar}: {x} vs {ptera}");
        if ar < 0.2 {
            assert!((x / jones - 1.0).abs() < 0.05, "AR {ar}: {x} vs {jones}");
        }
    }
}

/// Span efficiency e = C_L^2 / (pi AR C_D) of the steady plate on `points` at alpha = 0.01,
/// C_D from the pressure jump, the leading-edge suction and the side-edge suction.
fn span_efficiency(points: &[[f64; 2]], n_x: usize, n_y: usize) -> f64 {
    let span = tapered(n_y, n_x, SpanPanelling::Sine, points);
    let area = span.width();
    let tip = 2.0 * points[points.len() - 1][1];
    let (trial, cl) = steady_plate(span, n_x, 0.01);
    let cd = total_force(&trial).x / (0.5 * area);
    cl * cl / (PI * tip * tip / area * cd)
}

/// Validation: the induced drag of slender deltas (the planforms of
/// [`slender_deltas_match_pterasoftware_and_jones`]) against Jones' slender-wing theory,
/// whose span loading is elliptic: e = 1. At 64 x 8 and 128 x 16 (sine strips) e converges
/// at first order from above (1.0333, 1.0145 at AR 0.18; 1.0317, 1.0144 at AR 0.36) and its
/// extrapolation lands within 1% of 1. The side-edge suction carries half the pressure
/// drag here; taken on the tip legs alone it overshot, e 1.52 and 1.84 at AR 0.18, moving
/// away.
#[test]
fn slender_deltas_have_the_elliptic_span_efficiency() {
    for b in [0.05, 0.1] {
        let points = [[0.0, 0.1 * b], [1.0, b]];
        let coarse = span_efficiency(&points, 64, 8);
        let fine = span_efficiency(&points, 128, 16);
        let extrapolated = 2.0 * fine - coarse;
        println!(
            "delta, half span {b} at the trailing edge: e {coarse:.4} (64 x 8), {fine:.4} \
             (128 x 16), extrapolated {extrapolated:.4}"
        );
        assert!(coarse > fine && fine > 1.0, "b {b}: {coarse} {fine}");
        assert!((extrapolated - 1.0).abs() < 0.01, "b {b}: {extrapolated}");
    }
}
