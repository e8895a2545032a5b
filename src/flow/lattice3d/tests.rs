//! The lattice against analytic and published values (spec section 8, criteria 2 and 5-8).

use super::model::{LatticeModel, LatticeOptions, LatticeTrial};
use super::planform::{Outline, Taper};
use super::{Lattice, Span, SpanPanelling};
use crate::Vec2;
use crate::body::BodyGeometry;
use crate::flow::kernel::{CoreModel, Kernel};
use crate::flow::panel2d::{Panelling, Panels};
use crate::kinematics::{BodySamples, Frame, Midline, PitchHeave, Translation};
use std::f64::consts::PI;

const KERNEL: Kernel = Kernel {
    model: CoreModel::Rankine,
    radius: 1e-9,
};

fn options(span: Span, steady: bool, rollup: bool) -> LatticeOptions {
    LatticeOptions {
        kernel: KERNEL,
        wake_kernel: None,
        span,
        speed: 1.0,
        steady,
        rollup,
        d_t: None,
        tree_from: crate::flow::treecode3d::TREE_SEGMENTS,
        suction_fraction: 1.0 / PI,
        shed_fraction: Some(0.25),
    }
}

/// The chordwise stations of `mid` in `frame` at time t.
fn stations(mid: &dyn Midline, n_x: usize, t: f64, frame: &Frame) -> BodyGeometry {
    let panels = Panels::new(n_x, Panelling::Uniform, 1.0);
    BodyGeometry::in_frame(&BodySamples::new(mid, panels.sample_points(), t), frame)
}

/// Total force (pressure and suction) on the whole body.
fn total_force(trial: &LatticeTrial) -> Vec2 {
    let lat = &trial.lattice;
    (0..lat.n_x)
        .map(|i| trial.strips[i].total() * lat.dl_x[i])
        .sum::<Vec2>()
        + trial.suction.force
}

/// The steady plate at incidence alpha: the solved lattice and its lift coefficient on the
/// full area l_X 2 l_Y.
fn steady_plate(span: Span, n_x: usize, alpha: f64) -> (LatticeTrial, f64) {
    let model = LatticeModel::new(options(span, true, false), 1.0);
    let mid = Translation { length: 1.0, alpha };
    let geom = stations(&mid, n_x, 0.0, &Frame::swimming(1.0));
    let trial = model.solve(&geom, &model.factor(&geom));
    let width = trial.lattice.span.width();
    let cl = total_force(&trial).y / (0.5 * width);
    (trial, cl)
}

/// Steady lift slope of rectangular plates at N_X = 32, N_Y = 64 half-span (sine) against
/// the converged lifting-surface values of spec 6.1 (1%), and slender-wing theory pi AR / 2
/// at AR 0.2 (2%) (spec criterion 7). The pressure-integrated normal force equals the
/// Kutta-Joukowski force of the trailing-edge rings, U cos(alpha) sum Gamma_TE Delta l_Y,
/// by telescoping (to 1e-10).
#[test]
fn steady_lift_slope_matches_lifting_surface_values() {
    let alpha: f64 = 1e-3;
    let cases = [
        (0.2, PI * 0.2 / 2.0, 0.02),
        (1.0, 1.4603, 0.01),
        (2.0, 2.4746, 0.01),
        (4.0, 3.6123, 0.01),
        (8.0, 4.5864, 0.01),
        (20.0, 5.4339, 0.01),
    ];
    for (ar, reference, tol) in cases {
        let start = std::time::Instant::now();
        let (trial, cl) = steady_plate(Span::half(64, SpanPanelling::Sine, ar / 2.0), 32, alpha);
        let slope = cl / alpha;
        let err = slope / reference - 1.0;
        // Normal force from the pressure jump against U_tau sum Gamma_TE Delta l_Y.
        let lat = &trial.lattice;
        let n = lat.station_normal[0];
        let normal_force: f64 = (0..lat.n_x)
            .map(|i| trial.strips[i].total().dot(&Vec2::new(n.x, n.z)) * lat.dl_x[i])
            .sum();
        let te = lat.te_gamma(&trial.ring_gamma);
        let kj = 2.0 * alpha.cos() * (0..lat.n_y()).map(|j| te[j] * lat.span.dl(j)).sum::<f64>();
        let kj_err = (normal_force - kj).abs() / kj;
        println!(
            "AR {ar}: C_L_alpha {slope:.5} against {reference:.4}: {:+.3}%; pressure vs KJ \
             {kj_err:.1e}; {:.2} s",
            100.0 * err,
            start.elapsed().as_secs_f64()
        );
        assert!(err.abs() < tol, "AR {ar}: {slope} vs {reference}");
        assert!(kj_err < 1e-10, "AR {ar}: {kj_err}");
    }
}

/// The steady lift slope converges at first order (spec criterion 7): at AR 4 the change
/// from 8 x 16 to 16 x 32 half-span rings is about twice the change from 16 x 32 to 32 x 64,
/// and the first-order extrapolation 2 X(32 x 64) - X(16 x 32) lands within 0.1% of the
/// spec 6.1 value 3.6123.
#[test]
fn steady_lift_slope_converges_at_first_order() {
    let alpha = 1e-3;
    let slope = |n_x: usize| {
        let span = Span::half(2 * n_x, SpanPanelling::Sine, 2.0);
        steady_plate(span, n_x, alpha).1 / alpha
    };
    let (x8, x16, x32) = (slope(8), slope(16), slope(32));
    let ratio = (x8 - x16) / (x16 - x32);
    let extrapolated = 2.0 * x32 - x16;
    println!(
        "AR 4: {x8:.5}, {x16:.5}, {x32:.5}; ratio of changes {ratio:.3}; extrapolated \
         {extrapolated:.5} ({:+.3}% on 3.6123)",
        100.0 * (extrapolated / 3.6123 - 1.0)
    );
    assert!((1.6..2.5).contains(&ratio), "{ratio}");
    assert!((extrapolated / 3.6123 - 1.0).abs() < 1e-3, "{extrapolated}");
}

/// Signs (spec criterion 5): a nose-up plate swimming in -X carries positive rings
/// (downwash inside them), positive lift along +n, and the impulsive start's first-step lift
/// (the added-mass spike) is positive and larger than the steady lift.
#[test]
fn nose_up_plate_lifts_and_carries_positive_rings() {
    let alpha = 5f64.to_radians();
    let (trial, cl_steady) = steady_plate(Span::half(8, SpanPanelling::Uniform, 2.0), 8, alpha);
    assert!(trial.ring_gamma.iter().all(|&g| g > 0.0));
    assert!(cl_steady > 0.0);
    let dt = 1.0 / 8.0;
    let model = LatticeModel::new(
        options(Span::half(8, SpanPanelling::Uniform, 2.0), false, false),
        dt,
    );
    let mid = Translation { length: 1.0, alpha };
    let geom = stations(&mid, 8, dt, &Frame::swimming(1.0));
    let first = model.solve(&geom, &model.factor(&geom));
    let cl_first = total_force(&first).y / (0.5 * 4.0);
    println!("first-step C_L {cl_first:.4}, steady {cl_steady:.4}");
    assert!(cl_first > cl_steady, "{cl_first} vs {cl_steady}");
}

/// The influence matrix is unchanged by the recoil's rigid motion, a rotation about an axis
/// along Y and a translation in X-Z (spec criterion 6).
#[test]
fn influence_matrix_is_invariant_under_the_recoil_frame() {
    let mid = PitchHeave {
        length: 1.0,
        heave: 0.1,
        pitch: 0.3,
        axis: 0.2,
        omega: 3.0,
    };
    let span = Span::half(6, SpanPanelling::Sine, 1.5);
    let a = Lattice::new(&stations(&mid, 8, 0.4, &Frame::swimming(1.0)), &span, 0.05)
        .influence(&KERNEL);
    let moved = Frame {
        speed: 1.0,
        r_x: -0.2,
        r: 0.3,
        theta: 0.4,
        ..Default::default()
    };
    let b = Lattice::new(&stations(&mid, 8, 0.4, &moved), &span, 0.05).influence(&KERNEL);
    let scale = (0..a.nrows()).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            worst = worst.max((a[(i, j)] - b[(i, j)]).abs() / scale);
        }
    }
    println!("influence matrix under the recoil frame: {worst:.1e} of its largest entry");
    assert!(worst < 1e-14, "{worst}");
}

/// The half body with images equals the full span without (spec criterion 2): AR 4, 8 x 8 per
/// half, alpha = 5 deg, steady and 20 steps of an impulsive start with a free wake; and the
/// same on a tapered planform (half span 1 at the nose to 2 at the trailing edge), whose
/// side-edge suction takes both tips' legs on the full span and the image of the tip's
/// own leg on the half body.
#[test]
fn half_body_with_images_equals_the_full_span() {
    let alpha = 5f64.to_radians();
    let (n_x, n_y, l_y) = (8, 8, 2.0);
    let taper = || {
        let outline = Outline {
            s: vec![0.0, 1.0],
            l_y: vec![0.5 * l_y, l_y],
        };
        Taper::new(outline, &Panels::new(n_x, Panelling::Uniform, 1.0))
    };
    let pairs = [
        (
            "rectangle",
            Span::half(n_y, SpanPanelling::Sine, l_y),
            Span::full(n_y, SpanPanelling::Sine, l_y),
        ),
        (
            "taper",
            Span::half(n_y, SpanPanelling::Sine, 1.0).with_taper(taper()),
            Span::full(n_y, SpanPanelling::Sine, 1.0).with_taper(taper()),
        ),
    ];
    for (name, half, full) in pairs {
        let compare = |h: &LatticeTrial, f: &LatticeTrial| {
            let mut worst: f64 = 0.0;
            let scale = h.ring_gamma.iter().fold(0.0f64, |m, g| m.max(g.abs()));
            for i in 0..n_x {
                for j in 0..n_y {
                    let (gh, gf) = (
                        h.ring_gamma[i * n_y + j],
                        f.ring_gamma[i * 2 * n_y + n_y + j],
                    );
                    let mirror = f.ring_gamma[i * 2 * n_y + n_y - 1 - j];
                    worst = worst
                        .max((gh - gf).abs() / scale)
                        .max((gh - mirror).abs() / scale);
                }
            }
            let (fh, ff) = (total_force(h), total_force(f));
            let edge = |t: &LatticeTrial| t.strips.iter().map(|s| s.edge).sum::<Vec2>();
            let (eh, ef) = (edge(h), edge(f));
            worst
                .max((fh - ff).norm() / fh.norm())
                .max((eh - ef).norm() / fh.norm())
        };
        let (sh, _) = steady_plate(half.clone(), n_x, alpha);
        let (sf, _) = steady_plate(full.clone(), n_x, alpha);
        let steady = compare(&sh, &sf);
        let dt = 1.0 / n_x as f64;
        let mid = Translation { length: 1.0, alpha };
        let mut mh = LatticeModel::new(options(half, false, true), dt);
        let mut mf = LatticeModel::new(options(full, false, true), dt);
        let mut unsteady: f64 = 0.0;
        for k in 1..=20 {
            let geom = stations(&mid, n_x, k as f64 * dt, &Frame::swimming(1.0));
            let th = mh.solve(&geom, &mh.factor(&geom));
            let tf = mf.solve(&geom, &mf.factor(&geom));
            unsteady = unsteady.max(compare(&th, &tf));
            mh.accept(&th).unwrap();
            mf.accept(&tf).unwrap();
        }
        let edge = sh.strips.iter().map(|s| s.edge.x).sum::<f64>();
        println!(
            "{name}: half body with images against the full span: steady {steady:.1e}, 20 \
             steps {unsteady:.1e} (side-edge suction {edge:.3e})"
        );
        assert!(
            steady < 1e-11 && unsteady < 1e-11,
            "{name}: {steady} {unsteady}"
        );
    }
}

/// Impulsive start at alpha = 5 deg (spec criterion 8): the lift approaches the same
/// lattice's steady lift, within 1% by 40 half-chords travelled (AR 4, 8 x 8 half, U dt =
/// l / 8, frozen wake). Also prints the spec 6.2 [proto] table's stations.
#[test]
fn impulsive_start_approaches_the_steady_lift() {
    let alpha = 5f64.to_radians();
    let span = Span::half(8, SpanPanelling::Uniform, 2.0);
    let (_, cl_steady) = steady_plate(span.clone(), 8, alpha);
    let dt = 1.0 / 8.0;
    let mid = Translation { length: 1.0, alpha };
    let mut model = LatticeModel::new(options(span, false, false), dt);
    let geom0 = stations(&mid, 8, dt, &Frame::swimming(1.0));
    let influence = model.factor(&geom0);
    let mut cl = Vec::new();
    for k in 1..=160 {
        let geom = stations(&mid, 8, k as f64 * dt, &Frame::swimming(1.0));
        let trial = model.solve(&geom, &influence);
        cl.push(total_force(&trial).y / (0.5 * 4.0));
        model.accept(&trial).unwrap();
    }
    // s = 2 U t / c half-chords at step k: t = k dt.
    let at = |s: f64| cl[(s / 2.0 / dt).round() as usize - 1];
    println!(
        "C_L: t = dt {:.4}, s = 1 {:.4}, 2 {:.4}, 5 {:.4}, 10 {:.4}, 20 {:.4}, 40 {:.4}; steady {cl_steady:.4}",
        cl[0],
        at(1.0),
        at(2.0),
        at(5.0),
        at(10.0),
        at(20.0),
        at(40.0)
    );
    let err = (at(40.0) / cl_steady - 1.0).abs();
    assert!(err < 0.01, "{err}");
}

/// The bound sheet's mean velocity on a curved body (issue 11): at a mid-chord tip
/// collocation point of `waving3d-ar02`'s wave at AR 0.05, the spanwise part of
/// [`super::loads::sheet_velocity`] stays bounded as sine strips narrow the tip strip, while
/// the bound segments' field there, its own row's chordwise legs passing the point off their
/// plane at half a strip width, grows as the strips are refined: 12.7, 98.9, 511 against
/// 0.031 at N_Y 10, 20, 40 (per unit ring strength, elliptic along the span as at a tip).
#[test]
fn sheet_velocity_stays_bounded_at_narrow_tip_strips() {
    let case = crate::case::Case::load("waving3d-ar02", &[]).unwrap();
    let geom = stations(case.midline().as_ref(), 60, 0.3, &Frame::swimming(1.0));
    let l_y = 0.025;
    let spanwise = |n_y: usize| {
        let lat = Lattice::new(&geom, &Span::half(n_y, SpanPanelling::Sine, l_y), 0.004);
        let gamma: Vec<f64> = (0..lat.n())
            .map(|k| (1.0 - (lat.span.centre(k % n_y) / l_y).powi(2)).sqrt())
            .collect();
        let raw = lat.segments(&gamma).velocities(&KERNEL, &lat.colloc, true);
        let sheet = super::loads::sheet_velocity(&lat, &KERNEL, &gamma, &raw);
        let tip = 30 * n_y + n_y - 1;
        (raw[tip].y.abs(), sheet[tip].y.abs())
    };
    let v: Vec<(f64, f64)> = [10, 20, 40].iter().map(|&n| spanwise(n)).collect();
    println!("tip spanwise velocity, (raw, sheet) at N_Y 10, 20, 40: {v:.3?}");
    assert!(v[2].0 > 4.0 * v[0].0, "the raw field grows: {v:?}");
    let largest = v.iter().map(|p| p.1).fold(0.0, f64::max);
    assert!(v[2].1 <= 1.5 * v[0].1 && largest < 0.1 * v[2].0, "{v:?}");
}

mod tapered;
