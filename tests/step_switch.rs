//! A run whose time step changes once (Table 4.3's dt_0 until t_1, then dt_1): the time grid,
//! the forces through the switch, and the recoil, boundary layer and beam across it. Every
//! quantity differenced in time takes its own steps' sizes (variable-step backward
//! differences), so the switch leaves the momentum check intact and the run settles onto the
//! uniform run's solution.

mod runs;

use runs::{run, steps_per_period};
use undulate::record::StepRecord;

/// The mean of `f` over the last `per` records.
fn last_mean(recs: &[StepRecord], per: usize, f: impl Fn(&StepRecord) -> f64) -> f64 {
    recs[recs.len() - per..].iter().map(f).sum::<f64>() / per as f64
}

/// The largest |f| over `recs`.
fn largest<'a>(
    recs: impl IntoIterator<Item = &'a StepRecord>,
    f: impl Fn(&StepRecord) -> f64,
) -> f64 {
    recs.into_iter().map(|r| f(r).abs()).fold(0.0, f64::max)
}

/// `heave-garrick` (frozen wake) with 50 steps a period for two periods, then its 200: the
/// step lands on t_1 exactly and keeps dt after; pressure and impulse forces agree through
/// the switch as well as before it; a period after the switch the lift is the uniform run's,
/// and the last period's mean thrust is too.
#[test]
fn a_coarse_start_settles_onto_the_uniform_run() {
    let (case, uniform) = run("heave-garrick", &[]);
    let per = steps_per_period(&case);
    let period = case.midline().period().unwrap();
    let (dt0, t1) = (4.0 * period / per as f64, 2.0 * period);
    let start = [
        format!("time.start_dt={dt0}"),
        format!("time.start_until={t1}"),
    ];
    let (_, switched) = run("heave-garrick", &[&start[0], &start[1]]);
    let n0 = per / 2;
    assert!((switched[n0 - 1].loads.t - t1).abs() < 1e-12);
    let dt = period / per as f64;
    assert!((switched[n0].loads.t - switched[n0 - 1].loads.t - dt).abs() < 1e-12);
    assert!((switched.last().unwrap().loads.t - uniform.last().unwrap().loads.t).abs() < 1e-9);
    // The momentum check (lift from the fluid impulse) through the switch.
    let gap = |r: &StepRecord| r.loads.lift - r.loads.lift_impulse;
    let before = largest(&switched[n0 - 20..n0], gap);
    let after = largest(&switched[n0..n0 + 20], gap);
    // A period after the switch, step for step against the uniform run.
    let k = 3 * per;
    let peak = largest(&uniform[k..], |r| r.loads.lift);
    let offset = uniform.len() - switched.len();
    let apart = switched[k - offset..]
        .iter()
        .zip(&uniform[k..])
        .map(|(s, u)| {
            assert!((s.loads.t - u.loads.t).abs() < 1e-9);
            (s.loads.lift - u.loads.lift).abs()
        })
        .fold(0.0, f64::max);
    let mean = |recs: &[StepRecord]| last_mean(recs, per, |r| r.loads.thrust);
    let thrust = mean(&switched) / mean(&uniform) - 1.0;
    println!(
        "heave-garrick, dt x 4 until 2T: lift - impulse lift up to {before:.2e} before the switch, {after:.2e} after; \
         from 3T the lift within {:.2e} of the uniform run's peak; last-period mean thrust {thrust:+.2e}",
        apart / peak
    );
    assert!(after < 2.0 * before, "{after:e} vs {before:e}");
    assert!(apart < 1e-3 * peak, "{apart:e}");
    assert!(thrust.abs() < 1e-3, "{thrust:e}");
}

/// `eel-beam` (free wake, boundary layer from T, full recoil from 2T, the large-deflection
/// beam) with 50 steps a period until 3T, then its 100: the recoil's residuals stay below 1e-9
/// of the peak force and the beam's free ends closed at every step, across the switch too;
/// the last period's means settle onto the uniform run's.
#[test]
fn recoil_layer_and_beam_run_across_the_switch() {
    let (case, uniform) = run("eel-beam", &[]);
    let per = steps_per_period(&case);
    let period = case.midline().period().unwrap();
    let start = [
        format!("time.start_dt={}", 2.0 * period / per as f64),
        format!("time.start_until={}", 3.0 * period),
    ];
    let (_, switched) = run("eel-beam", &[&start[0], &start[1]]);
    let peak = largest(&switched, |r| r.loads.thrust.hypot(r.loads.lift));
    let active: Vec<&StepRecord> = switched.iter().filter(|r| r.recoil.active).collect();
    let residual = largest(active.iter().copied(), |r| {
        r.recoil
            .residual_x
            .abs()
            .max(r.recoil.residual_z.abs())
            .max(r.recoil.residual_moment.abs() / case.body.l)
    }) / peak;
    let beam = |r: &StepRecord| {
        r.beam.as_ref().map_or(f64::NAN, |b| {
            b.tail_m.abs().max(b.tail_f.abs()).max(b.tail_g.abs())
        })
    };
    let ends = largest(active.iter().copied(), beam) / peak;
    // The streamwise speed is left out: it is the sum of every step's net force since 2T, so
    // it keeps what the coarse stretch did (0.7% off after three periods), as a free run would.
    let means = |recs: &[StepRecord]| {
        [
            last_mean(recs, per, |r| r.loads.thrust),
            last_mean(recs, per, |r| r.loads.drag_x),
        ]
    };
    let (s, u) = (means(&switched), means(&uniform));
    let (thrust, drag) = (s[0] / u[0] - 1.0, s[1] / u[1] - 1.0);
    println!(
        "eel-beam, dt x 2 until 3T: {} steps with recoil, residuals up to {residual:.1e} and beam \
         ends up to {ends:.1e} of the peak force; last period against the uniform run: thrust \
         {thrust:+.2e}, drag {drag:+.2e}",
        active.len()
    );
    assert!(residual < 1e-9, "{residual:e}");
    assert!(ends < 1e-9, "{ends:e}");
    assert!(
        thrust.abs() < 1e-3 && drag.abs() < 1e-3,
        "{thrust:e} {drag:e}"
    );
}
