//! The lattice at AR 20 against the 2D panels (thesis Section 4.6.1; spec section 8,
//! criteria 11, 14 and 15): `waving3d-ar20` against `saithe-2d` at Table 4.1's amplitudes,
//! every quantity per unit span.

use undulate::record::StepRecord;
use undulate::sim::run_collect;
use undulate::validate::large_aspect::{self, Pair};

/// The `waving3d-ar20` rows of `undulate validate`, printed, and whether each passed, by name.
fn ar20_against_2d() -> Vec<(String, bool)> {
    let start = std::time::Instant::now();
    let anchors = large_aspect::against_2d();
    for a in &anchors {
        println!(
            "{}: {:.4e} (reference {:.4e}), error {:.4} (limit {})",
            a.name, a.computed, a.reference, a.error, a.tolerance
        );
    }
    println!("{:.1} s", start.elapsed().as_secs_f64());
    anchors
        .iter()
        .map(|a| (a.name.clone(), a.passed()))
        .collect()
}

/// Criterion 11 (Figs. 4.7-4.9): the centre strip's dp, the sideforce and moment with the
/// body's inertia and the mean thrust, per span, against the 2D panels.
#[test]
fn ar20_follows_2d_per_unit_span() {
    for (name, passed) in ar20_against_2d() {
        assert!(passed, "{name}");
    }
}

/// The largest recoil residual (Z force, moment on l) after t_r on the run's peak force.
fn worst_residual(recs: &[StepRecord]) -> f64 {
    let peak = recs
        .iter()
        .map(|r| r.loads.lift.hypot(r.loads.thrust))
        .fold(0.0, f64::max);
    recs.iter()
        .filter(|r| r.recoil.active)
        .map(|r| {
            r.recoil
                .residual_z
                .abs()
                .max(r.recoil.residual_moment.abs())
        })
        .fold(0.0, f64::max)
        / peak
}

/// Recoil at AR 20 (criteria 14, 15): from t_r = 1.25 T the residuals stay below 1e-9 of the
/// peak force every step, and over the last of 3 periods the amplitudes of R and Theta are
/// within 5% of the 2D recoil's with M_b 0.065 per span. Giving the 3D body the 2D mass per
/// span, 0.065 against the whole span's loads (the mix-up spec section 4 item 3 forbids),
/// still converges but its recoil is that of a body 20 times lighter.
#[test]
fn ar20_recoil_follows_2d() {
    let start = std::time::Instant::now();
    let (c3, c2) = large_aspect::cases(3.0, true, &[]);
    let r3 = run_collect(&c3).unwrap();
    let pair = Pair::of(&c3, &c2, &r3, &run_collect(&c2).unwrap());
    let r = pair.amplitudes(|r| r.recoil.r_z);
    let theta = pair.amplitudes(|r| r.recoil.theta);
    let res3 = worst_residual(&r3);
    println!(
        "AR 20 recoil: R {:.4e} against 2D {:.4e} ({:+.2}%), Theta {:.4e} against {:.4e} ({:+.2}%), residual {res3:.1e} ({:.1} s)",
        r.0,
        r.1,
        100.0 * (r.0 / r.1 - 1.0),
        theta.0,
        theta.1,
        100.0 * (theta.0 / theta.1 - 1.0),
        start.elapsed().as_secs_f64()
    );
    assert!(res3 < 1e-9, "{res3}");
    assert!((r.0 / r.1 - 1.0).abs() < 0.05, "R {r:?}");
    assert!((theta.0 / theta.1 - 1.0).abs() < 0.05, "Theta {theta:?}");
}

/// The boundary layer of the eel (Table 5.1's Re), from t = T.
const LAYER: [&str; 3] = [
    "boundary_layer.Re=3.3e4",
    "boundary_layer.s0=0.1",
    "boundary_layer.t_start_over_T=1.0",
];

/// The boundary layer on the lattice's strips (issue 11 item 2): each strip of the AR 20
/// plate carries its own layer on its own slip, the drag the sum of the strips' per-span drag
/// times their widths over both halves. Per unit span it is the 2D plate's within 2% over
/// the last of 2 periods (frozen wakes, no recoil). Before the strips, the centre strip's
/// drag per unit span was added to the whole span's loads, 2 l_Y = 20 times too little.
#[test]
fn ar20_strip_drag_per_span_follows_2d() {
    let start = std::time::Instant::now();
    let mut set: Vec<String> = LAYER.iter().map(|s| s.to_string()).collect();
    set.push("wake.rollup=false".into());
    let (c3, c2) = large_aspect::cases(2.0, false, &set);
    let pair = Pair::run(&c3, &c2);
    let (d3, d2) = pair.means(|r| r.loads.drag_x);
    let err = d3 / d2 - 1.0;
    println!(
        "AR 20 skin-friction drag per span: 3D {d3:.5e}, 2D {d2:.5e}: {:+.2}% ({:.1} s)",
        100.0 * err,
        start.elapsed().as_secs_f64()
    );
    assert!(d2 > 0.0 && err.abs() < 0.02, "{d3} vs {d2}");
}

/// `tests/data/waving3d-recoil.toml` (a waving plate of AR 4, Table 4.1's wave at five times
/// its amplitude, 10 x 4 rings on the half span, the mass 0.065 per unit span over the whole
/// span) with the full recoil (R_X, R, Theta) from t = T, the strips' boundary layer from
/// t = T and the large-amplitude beam, for three periods.
const FULL_RECOIL_3D: [&str; 6] = [
    "time.periods=3",
    "boundary_layer.Re=3.3e4",
    "boundary_layer.s0=0.1",
    "boundary_layer.t_start_over_T=1.0",
    "recoil.streamwise=true",
    "beam.model=\"large\"",
];

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Issue 11's must-show: on a 3D case with the full recoil, the strips' boundary layer and
/// the beam, the three recoil residuals stay below 1e-9 of the peak force and the beam's free
/// ends hold: M(l) / max |M| and max(|F(l)|, |G(l)|) / max(|F|, |G|) below 1e-9 every step
/// after t_r (the measures of the 2D beam test), with the drag in the balance.
#[test]
fn full_recoil_with_drag_and_beam_on_the_lattice() {
    let start = std::time::Instant::now();
    let set: Vec<String> = FULL_RECOIL_3D.iter().map(|s| s.to_string()).collect();
    let case =
        undulate::case::Case::parse(include_str!("data/waving3d-recoil.toml"), &set).unwrap();
    let recs = run_collect(&case).unwrap();
    let peak = recs
        .iter()
        .map(|r| r.loads.lift.hypot(r.loads.thrust))
        .fold(0.0, f64::max);
    let active: Vec<&StepRecord> = recs.iter().filter(|r| r.recoil.active).collect();
    let worst = |f: &dyn Fn(&StepRecord) -> f64| active.iter().map(|r| f(r)).fold(0.0, f64::max);
    let residual = worst(&|r| {
        let l = case.body.l;
        (r.recoil.residual_x.abs())
            .max(r.recoil.residual_z.abs())
            .max(r.recoil.residual_moment.abs() / l)
            / peak
    });
    let beam = |r: &StepRecord| r.beam.clone().expect("the case has a beam");
    let tail_m = worst(&|r| {
        let b = beam(r);
        b.tail_m.abs() / max_abs(&b.m)
    });
    let tail_f = worst(&|r| {
        let b = beam(r);
        b.tail_f.abs().max(b.tail_g.abs()) / max_abs(&b.f).max(max_abs(&b.g))
    });
    let drag = worst(&|r| r.loads.drag_x);
    println!(
        "3D full recoil + layer + beam: {} steps active, residuals {residual:.1e}, tail M {tail_m:.1e}, tail F, G {tail_f:.1e}, drag up to {drag:.3e} ({:.1} s)",
        active.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(active.len() >= 40);
    assert!(drag > 0.0, "the drag is in the balance");
    assert!(residual < 1e-9, "{residual}");
    assert!(tail_m < 1e-9 && tail_f < 1e-9, "{tail_m} {tail_f}");
}
