//! The bending moment distribution M(s, t) (thesis Chapter 6): free-end conditions from the
//! recoil, the standing wave of the small-amplitude example and the travelling wave of the
//! eel.

mod runs;

use runs::{run, steps_per_period};
use std::f64::consts::PI;
use undulate::beam::wave_speed;
use undulate::case::Case;
use undulate::record::{Beam, StepRecord};

fn beam(r: &StepRecord) -> &Beam {
    r.beam.as_ref().expect("the case has a beam")
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Largest |M(l)| / max_s |M| and max(|F(l)|, |G(l)|) / max_s max(|F|, |G|) over the steps with
/// the recoil on.
fn tail_residuals(recs: &[StepRecord]) -> (f64, f64) {
    let active = recs.iter().filter(|r| r.recoil.active).map(beam);
    active.fold((0.0, 0.0), |(m, f), b| {
        let force_scale = max_abs(&b.f).max(max_abs(&b.g));
        (
            m.max(b.tail_m.abs() / max_abs(&b.m)),
            f.max(b.tail_f.abs().max(b.tail_g.abs()) / force_scale),
        )
    })
}

/// The complex amplitude of M at node `i` at the motion's frequency over the last period.
fn harmonic(last: &[&Beam], i: usize) -> (f64, f64) {
    let n = last.len() as f64;
    let (re, im) = last.iter().enumerate().fold((0.0, 0.0), |(a, b), (k, m)| {
        let w = 2.0 * PI * k as f64 / n;
        (a + m.m[i] * w.cos(), b - m.m[i] * w.sin())
    });
    (im.atan2(re), 2.0 * re.hypot(im) / n)
}

fn node(b: &Beam, s: f64) -> usize {
    (0..b.s.len())
        .min_by(|&i, &j| (b.s[i] - s).abs().total_cmp(&(b.s[j] - s).abs()))
        .unwrap()
}

/// With the full recoil on, the large-amplitude equations integrated from the nose meet the
/// tail's free-end conditions to the recoil tolerance every step: M, F and G at s = l below
/// 1e-6 of the instant's largest value along the body, for both beam cases.
#[test]
fn free_ends_hold_where_the_recoil_balances_the_body() {
    for (name, set) in [("beam-small", vec![]), ("eel-beam", vec!["time.periods=4"])] {
        let (_, recs) = run(name, &set);
        let (m, f) = tail_residuals(&recs);
        println!("{name}: tail M / max M {m:.1e}, tail F, G / max F, G {f:.1e}");
        assert!(m < 1e-6 && f < 1e-6, "{name}: {m} {f}");
    }
}

/// The small-amplitude equations cannot meet the free-end conditions exactly: their tail
/// moment is what they neglect (the streamwise loads' lateral arms, arc length for X, and
/// without 6.49 the sections' rotational inertia). Reported, and bounded so that a broken
/// integration shows.
#[test]
fn small_amplitude_equations_leave_their_neglected_terms_at_the_tail() {
    let (_, recs) = run("beam-small", &["beam.model=\"small\""]);
    let (m, f) = tail_residuals(&recs);
    println!("beam-small, small-amplitude equations: tail M / max M {m:.2e}, tail F {f:.1e}");
    // The lateral force balance is exact in both; the moment's neglected terms are a few
    // per cent at the instants M is small along the whole body.
    assert!(f < 1e-6 && m < 0.1, "{m} {f}");
}

/// Section 6.3: over the middle of the body M is nearly a standing wave, its phase varying
/// by less than 30 degrees between s = 0.25 and 0.75 (Fig. 6.4b).
#[test]
fn small_amplitude_moment_is_a_standing_wave() {
    let (case, recs) = run("beam-small", &[]);
    let n = steps_per_period(&case);
    let last: Vec<&Beam> = recs[recs.len() - n..].iter().map(beam).collect();
    let phases: Vec<(f64, f64, f64)> = [0.25, 0.5, 0.75]
        .iter()
        .map(|&s| {
            let (phase, amp) = harmonic(&last, node(last[0], s));
            (s, phase.to_degrees(), amp)
        })
        .collect();
    println!("beam-small: (s, phase of M in degrees, amplitude) {phases:.4?}");
    let spread = phases
        .iter()
        .map(|p| (p.1 - phases[0].1 + 180.0).rem_euclid(360.0) - 180.0)
        .fold((0.0f64, 0.0f64), |(lo, hi), d| (lo.min(d), hi.max(d)));
    println!("phase spread {:.1} degrees", spread.1 - spread.0);
    assert!(spread.1 - spread.0 < 30.0);
}

/// Section 6.4: the eel's bending moment travels tailwards faster than the body wave (the
/// thesis: about 6 against V = 1.43); the small-amplitude equations' M differs from the
/// large-amplitude one by a few per cent (Fig. 6.5); the sections' rotational inertia changes
/// M by less than 1%.
#[test]
fn eel_moment_travels_tailwards() {
    let set = |model: &str| {
        vec![
            "time.periods=4".to_string(),
            format!("beam.model=\"{model}\""),
        ]
    };
    let runs: Vec<(Case, Vec<StepRecord>)> = ["large", "small", "small-rotary"]
        .iter()
        .map(|m| {
            let s = set(m);
            run(
                "eel-beam",
                &s.iter().map(|x| x.as_str()).collect::<Vec<_>>(),
            )
        })
        .collect();
    let (case, large) = &runs[0];
    let n = steps_per_period(case);
    let last = |recs: &[StepRecord]| -> Vec<Beam> {
        recs[recs.len() - n..]
            .iter()
            .map(|r| beam(r).clone())
            .collect()
    };
    let (l, small, rotary) = (last(large), last(&runs[1].1), last(&runs[2].1));
    let t: Vec<f64> = l.iter().map(|b| b.t).collect();
    let m: Vec<Vec<f64>> = l.iter().map(|b| b.m.clone()).collect();
    let period = case.midline().period().unwrap();
    let speed = wave_speed(&l[0].s, &t, &m, 0.2, 0.8, period).expect("M crosses zero");
    let body_wave = 11.35 / 7.95;
    let peak = l.iter().map(|b| max_abs(&b.m)).fold(0.0, f64::max);
    let differ = |a: &[Beam], b: &[Beam]| {
        a.iter()
            .zip(b)
            .flat_map(|(x, y)| x.m.iter().zip(&y.m).map(|(p, q)| (p - q).abs()))
            .fold(0.0, f64::max)
            / peak
    };
    let (small_vs_large, rotary_effect) = (differ(&l, &small), differ(&rotary, &small));
    println!(
        "eel-beam: M wave speed {speed:.2} (body wave {body_wave:.2}); small vs large {:.2}% of \
         max M, rotational inertia {:.3}%",
        100.0 * small_vs_large,
        100.0 * rotary_effect
    );
    assert!(speed > 2.0 * body_wave && speed < 15.0, "{speed}");
    assert!(small_vs_large > 1e-3 && small_vs_large < 0.2);
    assert!(rotary_effect < 0.01);
}
