//! Validation anchors of Chapters 5 and 6 (DESIGN.md): the Blasius layer, the oscillating
//! stream through the whole pipeline against Lighthill, and the conservation the full recoil
//! and the beam must show.

use super::anchors::Anchor;
use super::lighthill::SmallFrequency;
use crate::boundary_layer::blasius::Blasius;
use crate::boundary_layer::keller::BoundaryLayer;
use crate::case::Case;
use crate::record::StepRecord;
use crate::sim::run_collect;
use std::f64::consts::PI;

fn run(name: &str, overrides: &[&str]) -> (Case, Vec<StepRecord>) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let case = Case::load(name, &overrides).expect("built-in cases are valid");
    let recs = run_collect(&case).expect("built-in cases run");
    (case, recs)
}

/// Blasius f''(0) against 0.332057 (eq 5.38).
pub fn blasius() -> Anchor {
    Anchor::relative(
        "Blasius f''(0)",
        0.332057,
        Blasius::solve().fpp0,
        1e-5 / 0.332057,
    )
}

/// The plate in U (1 + B cos wt), B = 0.01, run end to end (panel method, outer velocity,
/// boundary layer, /drag): the oscillating part of E sqrt(s) over the last of three periods
/// against Lighthill where `valid(omega s)`, as a fraction of the local amplitude.
fn oscillating_stream(
    label: &str,
    omega: f64,
    steps_per_period: usize,
    valid: impl Fn(f64) -> bool,
    reference: impl Fn(f64, f64) -> (f64, f64),
) -> Anchor {
    let set = [
        "motion.B=0.01".to_string(),
        format!("motion.omega={omega}"),
        format!("time.steps_per_period={steps_per_period}"),
        "time.periods=3.25".into(),
        "body.N=4".into(),
        "boundary_layer.stations=200".into(),
        "boundary_layer.J=80".into(),
        "boundary_layer.stretch=40".into(),
    ];
    let (case, recs) = run(
        "oscillating-bl",
        &set.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    let cfg = case.boundary_layer.clone().expect("the case has a layer");
    let grid = cfg.grid();
    let base = BoundaryLayer::steady_plate(grid.clone(), cfg.scheme)
        .expect("steady plate")
        .reduced_skin_friction();
    let mut worst: f64 = 0.0;
    for r in &recs[recs.len() - steps_per_period..] {
        let d = r.drag.as_ref().expect("the layer has started");
        for (i, &s) in grid.s.iter().enumerate() {
            if valid(omega * s) {
                let osc = (d.e_upper[i] * s.sqrt() - base[i]) / 0.01;
                let (value, amplitude) = reference(omega * s, omega * r.t());
                worst = worst.max((osc - value).abs() / amplitude);
            }
        }
    }
    Anchor::new(
        format!("oscillating stream (end to end) {label}: error / ampl."),
        0.0,
        worst,
        worst,
        0.03,
    )
}

/// Large reduced frequency, omega s > 10, against 5.42b; small, omega s < 0.3, against
/// Lighthill's series carried to eight terms (5.42a is its first two, 7% off at 0.3).
pub fn oscillating_stream_anchors() -> Vec<Anchor> {
    let series = SmallFrequency::new(8);
    vec![
        oscillating_stream(
            "ws > 10, 5.42b",
            100.0,
            400,
            |x| x > 10.0,
            |x, wt| (x.sqrt() * (wt + PI / 4.0).cos(), x.sqrt()),
        ),
        oscillating_stream(
            "ws < 0.3, series",
            0.3,
            200,
            |x| x < 0.3,
            |x, wt| series.oscillation(x, wt),
        ),
    ]
}

/// The eel with the full recoil and the large-amplitude beam: streamwise, lateral and moment
/// residuals, and the beam's tail values, against the peak (Sections 5.6, 6.2.1).
pub fn full_recoil_and_beam() -> Vec<Anchor> {
    let (case, recs) = run("eel-beam", &["time.periods=4"]);
    let active: Vec<&StepRecord> = recs.iter().filter(|r| r.recoil.active).collect();
    let peak = recs
        .iter()
        .map(|r| r.loads.thrust.hypot(r.loads.lift))
        .fold(0.0, f64::max);
    let worst = |f: &dyn Fn(&StepRecord) -> f64| active.iter().map(|r| f(r)).fold(0.0, f64::max);
    let max_abs = |v: &[f64]| v.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    let beam = |r: &StepRecord| r.beam.clone().expect("the case has a beam");
    let rows = [
        (
            "full recoil: max |X-force residual| / peak force",
            worst(&|r| r.recoil.residual_x.abs() / peak),
        ),
        (
            "full recoil: max |Z-force residual| / peak force",
            worst(&|r| r.recoil.residual_z.abs() / peak),
        ),
        (
            "full recoil: max |moment residual| / (peak force l)",
            worst(&|r| r.recoil.residual_moment.abs() / (peak * case.body.l)),
        ),
        (
            "beam: max |M(l)| / max |M|",
            worst(&|r| {
                let b = beam(r);
                b.tail_m.abs() / max_abs(&b.m)
            }),
        ),
        (
            "beam: max |F(l)|, |G(l)| / max |F|, |G|",
            worst(&|r| {
                let b = beam(r);
                b.tail_f.abs().max(b.tail_g.abs()) / max_abs(&b.f).max(max_abs(&b.g))
            }),
        ),
    ];
    // The recoil's residuals at its solver's tolerance (issue 5), the beam's tail values at
    // the issue 6 bound.
    rows.into_iter()
        .map(|(name, e)| {
            let tol = if name.starts_with("full recoil") {
                1e-9
            } else {
                1e-6
            };
            Anchor::new(format!("eel-beam {name}"), 0.0, e, e, tol)
        })
        .collect()
}
