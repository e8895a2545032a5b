//! Validation anchors (DESIGN.md): each runs a built-in case and compares it with theory.

use super::theory::{
    PitchHeaveTheory, WAGNER_EXACT, garrick_for_case, garrick_heave_ct, theodorsen,
};
use super::wu::WavingPlate;
use crate::case::{Case, Motion};
use crate::record::StepRecord;
use crate::sim::run_collect;
use nalgebra::Complex;
use std::f64::consts::PI;

/// One comparison: what, the reference value, what we computed, the error and its bound.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Anchor {
    /// What is compared, with the case and the thesis equation.
    pub name: String,
    /// The reference (analytic, or a second method).
    pub reference: f64,
    /// What the program computed.
    pub computed: f64,
    /// Error as the anchor defines it (relative unless the name says otherwise).
    pub error: f64,
    /// Largest error that passes.
    pub tolerance: f64,
}

/// `undulate validate --json`: the anchor table for machines.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    /// Whether every anchor passed.
    pub passed: bool,
    /// The anchors, in the order of the text table.
    pub anchors: Vec<AnchorRow>,
}

/// One anchor of a [`Report`]: its fields and whether it passed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AnchorRow {
    #[serde(flatten)]
    pub anchor: Anchor,
    /// error <= tolerance.
    pub passed: bool,
}

impl Report {
    /// The report of `anchors`.
    pub fn of(anchors: &[Anchor]) -> Self {
        Report {
            passed: anchors.iter().all(Anchor::passed),
            anchors: anchors
                .iter()
                .map(|a| AnchorRow {
                    anchor: a.clone(),
                    passed: a.passed(),
                })
                .collect(),
        }
    }
}

impl Anchor {
    pub fn new(
        name: impl Into<String>,
        reference: f64,
        computed: f64,
        error: f64,
        tol: f64,
    ) -> Self {
        Anchor {
            name: name.into(),
            reference,
            computed,
            error,
            tolerance: tol,
        }
    }

    pub fn relative(name: impl Into<String>, reference: f64, computed: f64, tol: f64) -> Self {
        let err = (computed - reference).abs() / reference.abs();
        Anchor::new(name, reference, computed, err, tol)
    }

    pub fn passed(&self) -> bool {
        self.error <= self.tolerance
    }
}

fn load(name: &str, overrides: &[String]) -> Case {
    Case::load(name, overrides).expect("built-in cases are valid")
}

fn run(case: &Case) -> Vec<StepRecord> {
    run_collect(case).expect("built-in cases run")
}

fn alpha_and_speed(case: &Case) -> (f64, f64) {
    match case.motion {
        Motion::Steady { speed, alpha } | Motion::Impulsive { speed, alpha } => (alpha, speed),
        _ => panic!("{} is not a translating plate", case.name),
    }
}

/// Steady plate (2.50-2.52, 2.60-2.62): total circulation, the bound distribution away from
/// the edges (each vortex against the thin-airfoil circulation it represents), suction, and
/// the cancelling X-force.
pub fn steady_plate(n: usize) -> Vec<Anchor> {
    let case = load("plate-steady", &[format!("body.N={n}")]);
    let (alpha, u) = alpha_and_speed(&case);
    let l = case.body.l;
    let rec = run(&case).pop().expect("one step");
    let gamma = &rec.loads.gamma;
    let total: f64 = gamma.iter().sum();
    let exact_total = PI * l * u * alpha.sin();
    // Bound vortex j carries the sheet between collocation points j-1 and j (the nose for
    // j = 0): compare Gamma_j with the integral of gamma = 2U sin(alpha) sqrt((l - s)/s) over
    // that interval, U l sin(alpha) [th + sin th] with s = l(1 - cos th)/2.
    let theta = |s: f64| (1.0 - 2.0 * s / l).acos();
    let prim = |s: f64| u * l * alpha.sin() * (theta(s) + theta(s).sin());
    let (s, sc) = (&rec.body.s, &rec.loads.sc);
    let dist_err = (1..gamma.len())
        .filter(|&j| s[j] >= 0.1 * l && s[j + 1] <= 0.9 * l)
        .map(|j| {
            let exact = prim(sc[j]) - prim(sc[j - 1]);
            (gamma[j] - exact).abs() / exact.abs()
        })
        .fold(0.0, f64::max);
    let suction_exact = PI * l * u * u * alpha.sin().powi(2);
    let net_x = rec.loads.thrust;
    vec![
        Anchor::relative(
            format!("steady plate N={n}: sum Gamma = pi l U sin(alpha)"),
            exact_total,
            total,
            1e-6,
        ),
        Anchor::new(
            format!("steady plate N={n}: bound distribution, max rel. error on 0.1 < s < 0.9"),
            0.0,
            dist_err,
            dist_err,
            0.01,
        ),
        Anchor::relative(
            format!("steady plate N={n}: suction = pi rho l U^2 sin^2(alpha)"),
            suction_exact,
            rec.loads.suction,
            0.01,
        ),
        Anchor::new(
            format!("steady plate N={n}: net X-force / suction"),
            0.0,
            net_x,
            net_x.abs() / suction_exact,
            0.01,
        ),
    ]
}

/// C_L(t)/C_L(inf) of the impulsively started plate with N panels, at step times; time step
/// `dt`, or l/(N U) (eq 2.93) when `None`.
pub fn wagner_history(n: usize, dt: Option<f64>) -> (Vec<f64>, Vec<f64>) {
    let mut set = vec![format!("body.N={n}"), "time.t_end=5.2".into()];
    set.extend(dt.map(|dt| format!("time.dt={dt}")));
    let case = load("wagner", &set);
    let (alpha, _) = alpha_and_speed(&case);
    let cl_inf = 2.0 * PI * alpha.sin();
    let recs = run(&case);
    (
        recs.iter().map(|r| r.t()).collect(),
        recs.iter().map(|r| r.loads.cl / cl_inf).collect(),
    )
}

/// The first step of an impulsive start at a small incidence (`wagner`, alpha = 0.001 rad,
/// dt = 0.02): the bound circulation against the continuous plate's with a point vortex of
/// the opposite circulation a distance d = k U dt behind its edge on the chord line,
/// Gamma = pi U l alpha sqrt(d / (l + d)) (the quasi-steady pi U l alpha times
/// 1 / (1 + R(d)), R(d) = sqrt((l + d) / d) - 1 the bound circulation a unit vortex at d
/// induces). It checks where the solve puts the shed vortex on cosine panels.
pub fn first_shed_vortex(n: usize) -> Anchor {
    const DT: f64 = 0.02;
    let set = [
        format!("body.N={n}"),
        "motion.alpha=0.001".into(),
        format!("time.dt={DT}"),
        format!("time.t_end={DT}"),
    ];
    let case = load("wagner", &set);
    let (alpha, u) = alpha_and_speed(&case);
    let (l, d) = (case.body.l, case.wake.k * u * DT);
    let exact = PI * u * l * alpha.sin() * (d / (l + d)).sqrt();
    let recs = run(&case);
    Anchor::relative(
        format!(
            "impulsive start N={n}, first step: bound circulation against a point vortex k U dt behind a plate"
        ),
        exact,
        recs[0].loads.gamma.iter().sum(),
        1e-3,
    )
}

/// Linear interpolation of a sampled history.
fn interp(t: &[f64], y: &[f64], at: f64) -> f64 {
    let i = t.partition_point(|&x| x < at).clamp(1, t.len() - 1);
    let f = (at - t[i - 1]) / (t[i] - t[i - 1]);
    y[i - 1] + f * (y[i] - y[i - 1])
}

/// Wagner (Section 2.9): C_L/C_L(inf) at s = 2, 5, 10 half-chords (t = s c / 2U), time step
/// `dt` or l/(N U).
pub fn wagner(n: usize, dt: Option<f64>) -> Vec<Anchor> {
    let (t, ratio) = wagner_history(n, dt);
    WAGNER_EXACT
        .iter()
        .filter(|(s, _)| *s >= 2.0)
        .map(|&(s, phi)| {
            Anchor::relative(
                format!("Wagner N={n}: C_L/C_L(inf) at s = {s} half-chords"),
                phi,
                interp(&t, &ratio, s / 2.0),
                0.02,
            )
        })
        .collect()
}

/// Samples of the last full period of a periodic run.
fn last_period(case: &Case, recs: &[StepRecord]) -> Vec<StepRecord> {
    let (dt, _) = case.timing().expect("valid");
    let period = case.midline().period().expect("periodic");
    let per = (period / dt).round() as usize;
    recs[recs.len() - per..].to_vec()
}

/// Means over the last full period of a run: thrust and input-power coefficients (on
/// 0.5 rho U^2 l and 0.5 rho U^3 l; power as `/loads.power`, in the frame swimming at U)
/// and the share of the thrust that is leading-edge suction.
#[derive(Clone, Copy, Debug)]
struct Means {
    ct: f64,
    cp: f64,
    suction_share: f64,
}

impl Means {
    /// Froude efficiency, thrust U over input power.
    fn efficiency(&self) -> f64 {
        self.ct / self.cp
    }
}

fn period_means(case: &Case) -> Means {
    let recs = last_period(case, &run(case));
    let mean = |f: fn(&StepRecord) -> f64| recs.iter().map(f).sum::<f64>() / recs.len() as f64;
    let (thrust, power) = (mean(|r| r.loads.thrust), mean(|r| r.loads.power));
    let (u, l) = (case.speed(), case.body.l);
    let q = 0.5 * u * u * l;
    Means {
        ct: thrust / q,
        cp: power / (q * u),
        suction_share: mean(|r| r.loads.suction) / thrust,
    }
}

/// First Fourier harmonic of y(t) over one period: complex amplitude c, y ~ Re(c e^{iwt}).
fn first_harmonic(t: &[f64], y: &[f64], omega: f64) -> Complex<f64> {
    let sum: Complex<f64> = t
        .iter()
        .zip(y)
        .map(|(&t, &y)| y * Complex::from_polar(1.0, -omega * t))
        .sum();
    sum * (2.0 / t.len() as f64)
}

fn pitch_heave_theory(case: &Case) -> PitchHeaveTheory {
    match case.motion {
        Motion::PitchHeave {
            speed,
            heave,
            pitch,
            b,
            omega,
        } => PitchHeaveTheory::new(case.body.l, speed, heave, pitch, b, omega),
        _ => panic!("{} is not a pitch-heave case", case.name),
    }
}

/// Linear theories (Theodorsen, Garrick, Wu) are compared in the small-amplitude limit: the
/// case with its amplitudes (heave and pitch; waving A and B) divided by this. The lift
/// scales back with it, thrust and power with its square. At `pitch-heave`'s own amplitudes (pitch 0.1 rad) the
/// thrust is some 7% below the linear limit (issue 16's note).
const LINEAR_LIMIT: f64 = 10.0;

/// The pitch-heave case `name` with `overrides`, its amplitudes divided by [`LINEAR_LIMIT`].
fn small_amplitude(name: &str, overrides: &[String]) -> Case {
    let Motion::PitchHeave { heave, pitch, .. } = load(name, overrides).motion else {
        panic!("{name} is not a pitch-heave case")
    };
    let mut all = overrides.to_vec();
    all.push(format!("motion.A={}", heave / LINEAR_LIMIT));
    all.push(format!("motion.B={}", pitch / LINEAR_LIMIT));
    load(name, &all)
}

/// Pitching and heaving plate (Section 2.10): lift amplitude and phase against
/// Theodorsen/Johnson once periodic, in the small-amplitude limit, with N panels and the
/// thesis' 160 steps a period.
pub fn pitch_heave(n: usize) -> Vec<Anchor> {
    let set = [format!("body.N={n}"), "time.steps_per_period=160".into()];
    let case = small_amplitude("pitch-heave", &set);
    let th = pitch_heave_theory(&case);
    let recs = last_period(&case, &run(&case));
    let t: Vec<f64> = recs.iter().map(|r| r.t()).collect();
    let cl: Vec<f64> = recs.iter().map(|r| r.loads.cl).collect();
    let c = first_harmonic(&t, &cl, th.omega);
    let c_ref = th.cl_amplitude();
    let phase = ((c / c_ref).arg()).to_degrees();
    vec![
        Anchor::relative(
            format!(
                "pitch-heave N={n}, amplitudes / {LINEAR_LIMIT}: C_L amplitude x {LINEAR_LIMIT} (Theodorsen)"
            ),
            LINEAR_LIMIT * c_ref.norm(),
            LINEAR_LIMIT * c.norm(),
            0.02,
        ),
        Anchor::new(
            format!("pitch-heave N={n}, amplitudes / {LINEAR_LIMIT}: C_L phase error, degrees"),
            c_ref.arg().to_degrees(),
            c.arg().to_degrees(),
            phase.abs(),
            2.0,
        ),
    ]
}

/// Pitching and heaving plate: the pressure jump at four instants of the first half of the
/// last period against Johnson's distribution on 0.1 l < s < 0.95 l, as the largest error on
/// the instant's peak |dp| (Fig. 2.13), with N panels and `steps_per_period` steps.
pub fn pitch_heave_pressure(n: usize, steps_per_period: usize) -> Vec<Anchor> {
    let case = load(
        "pitch-heave",
        &[
            format!("body.N={n}"),
            format!("time.steps_per_period={steps_per_period}"),
        ],
    );
    let th = pitch_heave_theory(&case);
    let recs = last_period(&case, &run(&case));
    let per = recs.len();
    let l = case.body.l;
    (1..=4)
        .map(|q| {
            let r = &recs[q * per / 8 - 1];
            let (sc, dp) = (&r.loads.sc, &r.loads.dp);
            let keep: Vec<usize> = (0..sc.len())
                .filter(|&j| sc[j] > 0.1 * l && sc[j] < 0.95 * l)
                .collect();
            let exact: Vec<f64> = keep.iter().map(|&j| th.dp(sc[j], r.t())).collect();
            let peak = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = keep
                .iter()
                .zip(&exact)
                .map(|(&j, e)| (dp[j] - e).abs())
                .fold(0.0, f64::max)
                / peak;
            Anchor::new(
                format!(
                    "pitch-heave N={n}, T/dt={steps_per_period}: dp at t = {:.3}, max error / peak",
                    r.t()
                ),
                0.0,
                err,
                err,
                0.05,
            )
        })
        .collect()
}

/// Heaving plate: mean thrust coefficient over the last period against Garrick.
pub fn garrick(n: usize) -> Anchor {
    let case = load("heave-garrick", &[format!("body.N={n}")]);
    let Motion::PitchHeave {
        speed,
        heave,
        omega,
        ..
    } = case.motion
    else {
        panic!("heave-garrick is a pitch-heave case")
    };
    let c = case.body.l;
    let k = omega * c / (2.0 * speed);
    Anchor::relative(
        format!(
            "heave N={n}: mean C_T against Garrick (k = {k}, H/c = {})",
            heave / c
        ),
        garrick_heave_ct(k, heave / c),
        period_means(&case).ct,
        0.03,
    )
}

/// Garrick (1936) on a pitching and heaving plate with a frozen wake (`pitch-heave`, or
/// `heave-garrick`) with `overrides`, in the small-amplitude limit: mean thrust, input power
/// (in the frame swimming at U) and Froude efficiency over the last period.
pub fn garrick_power(name: &str, overrides: &[String]) -> Vec<Anchor> {
    let case = small_amplitude(name, overrides);
    let Motion::PitchHeave {
        speed,
        heave,
        pitch,
        b,
        omega,
    } = case.motion
    else {
        panic!("{name} is not a pitch-heave case")
    };
    let (ct, cp) = garrick_for_case(case.body.l, speed, heave, pitch, b, omega);
    let m = period_means(&case);
    let what: Vec<&str> = std::iter::once(name)
        .chain(overrides.iter().map(String::as_str))
        .collect();
    let (what, back) = (what.join(" "), LINEAR_LIMIT * LINEAR_LIMIT);
    vec![
        Anchor::relative(
            format!("{what}, amplitudes / {LINEAR_LIMIT}: mean C_T x {back} against Garrick"),
            back * ct,
            back * m.ct,
            0.03,
        ),
        Anchor::relative(
            format!(
                "{what}, amplitudes / {LINEAR_LIMIT}: mean power coefficient x {back} against Garrick"
            ),
            back * cp,
            back * m.cp,
            0.03,
        ),
        Anchor::relative(
            format!("{what}, amplitudes / {LINEAR_LIMIT}: Froude efficiency against Garrick"),
            ct / cp,
            m.efficiency(),
            0.03,
        ),
    ]
}

/// Wu (1961): mean thrust and input power of `waving-small` over the last period against the
/// small-amplitude waving plate ([`WavingPlate`]), with its uniform envelope or (`linear`)
/// with the linear envelope h = B s sin(ks - omega t), zero at the nose and waving-small's
/// A = 0.05 at the tail (B = 0.025, l = 2).
pub fn wu(linear: bool) -> Vec<Anchor> {
    let (label, mut set) = if linear {
        (
            "waving-small, linear envelope",
            vec!["motion.A=0".to_string(), "motion.B=0.025".to_string()],
        )
    } else {
        ("waving-small", vec![])
    };
    if let Motion::Waving { a, b_amp, .. } = load("waving-small", &set).motion {
        set.push(format!("motion.A={}", a / LINEAR_LIMIT));
        set.push(format!("motion.B={}", b_amp / LINEAR_LIMIT));
    }
    let case = load("waving-small", &set);
    let theory = match case.motion {
        Motion::Waving {
            speed,
            a,
            alpha,
            b_amp,
            beta,
            b,
            k,
            omega,
            xi,
            free: false,
            ..
        } if alpha == 0.0 && beta == 1.0 => {
            WavingPlate::new(case.body.l, speed, a, b_amp, b, k, omega, xi).means()
        }
        _ => panic!("waving-small is a held-speed waving plate with a linear envelope"),
    };
    let m = period_means(&case);
    let back = LINEAR_LIMIT * LINEAR_LIMIT;
    vec![
        Anchor::relative(
            format!("{label}, amplitudes / {LINEAR_LIMIT}: mean C_T x {back} against Wu (1961)"),
            back * theory.thrust(),
            back * m.ct,
            0.03,
        ),
        Anchor::relative(
            format!(
                "{label}, amplitudes / {LINEAR_LIMIT}: mean power coefficient x {back} against Wu (1961)"
            ),
            back * theory.power,
            back * m.cp,
            0.03,
        ),
    ]
}

/// A trend: `values`, at increasing values of a parameter, must all rise (`rising`) or all
/// fall. Computed (and the error, when positive) is the largest relative step the wrong way.
fn trend(name: &str, values: &[f64], rising: bool) -> Anchor {
    let sign = if rising { 1.0 } else { -1.0 };
    let worst = values
        .windows(2)
        .map(|w| -sign * (w[1] - w[0]) / w[0].abs())
        .fold(f64::NEG_INFINITY, f64::max);
    Anchor::new(
        format!("{name} {values:.4?}"),
        0.0,
        worst,
        worst.max(0.0),
        0.0,
    )
}

/// Lighthill's (1975) small-amplitude lunate tail as Section 2.11.1 runs it (`lunate-small`,
/// frozen wake). Lighthill's curves of Fig. 2.15 are the linear theory of Garrick (1936): mean
/// thrust, power and efficiency against it, and the mean thrust coefficient of eq 2.109 (on
/// 0.5 rho omega^2 A^2 l) at the other points run here; the roll-up check of Fig. 2.14
/// ([`lunate_rollup`]); then the trends of Fig. 2.15 and of
/// Lighthill (1970) (Chapter 1): that C_T and the Froude efficiency both fall with the reduced
/// frequency (sigma = 0.5, 1, 2 at theta = 0.4); that with the feathering parameter
/// theta = UB/(omega A) (eq 2.110; 0, 0.4, 0.8 at sigma = 1) the thrust falls and the
/// efficiency rises; that most of the thrust is suction at theta = 0.4 and all of it at
/// theta = 0.
pub fn lunate_small() -> Vec<Anchor> {
    let base = load("lunate-small", &[]);
    let Motion::PitchHeave {
        speed, heave, b, ..
    } = base.motion
    else {
        panic!("lunate-small is a pitch-heave case")
    };
    let l = base.body.l;
    // The run's means, its C_T (2.109) and Lighthill's, at (sigma, theta).
    let at = |sigma: f64, theta: f64| {
        let omega = 2.0 * sigma * speed / l;
        let pitch = theta * omega * heave / speed;
        let scale = (speed / (omega * heave)).powi(2);
        let m = period_means(&load(
            "lunate-small",
            &[format!("motion.omega={omega}"), format!("motion.B={pitch}")],
        ));
        let theory = garrick_for_case(l, speed, heave, pitch, b, omega).0 * scale;
        let row = Anchor::relative(
            format!(
                "lunate-small: C_T (2.109) at sigma = {sigma}, theta = {theta} against Lighthill"
            ),
            theory,
            m.ct * scale,
            0.03,
        );
        (row, m)
    };
    let by_sigma = [at(0.5, 0.4), at(1.0, 0.4), at(2.0, 0.4)];
    let by_theta = [at(1.0, 0.0), at(1.0, 0.4), at(1.0, 0.8)];
    let thrust = |v: &[(Anchor, Means)]| v.iter().map(|x| x.0.computed).collect::<Vec<_>>();
    let efficiency = |v: &[(Anchor, Means)]| v.iter().map(|x| x.1.efficiency()).collect::<Vec<_>>();
    let (share, heave_share) = (by_theta[1].1.suction_share, by_theta[0].1.suction_share);
    let mut anchors = garrick_power("lunate-small", &[]);
    anchors.push(lunate_rollup());
    anchors.extend(
        [&by_sigma[0], &by_sigma[2], &by_theta[0], &by_theta[2]]
            .into_iter()
            .map(|x| x.0.clone()),
    );
    anchors.extend([
        trend(
            "lunate-small: C_T (2.109) falls with sigma = 0.5, 1, 2",
            &thrust(&by_sigma),
            false,
        ),
        trend(
            "lunate-small: efficiency falls with sigma = 0.5, 1, 2",
            &efficiency(&by_sigma),
            false,
        ),
        trend(
            "lunate-small: C_T (2.109) falls with theta = 0, 0.4, 0.8",
            &thrust(&by_theta),
            false,
        ),
        trend(
            "lunate-small: efficiency rises with theta = 0, 0.4, 0.8",
            &efficiency(&by_theta),
            true,
        ),
        Anchor::new(
            "lunate-small: suction / thrust at theta = 0.4 (most of it: at least 0.5)",
            0.5,
            share,
            (0.5 - share).max(0.0),
            0.0,
        ),
        Anchor::new(
            "lunate-small: suction / thrust at theta = 0 (all of it)",
            1.0,
            heave_share,
            (heave_share - 1.0).abs(),
            0.01,
        ),
    ]);
    anchors
}

/// Fig. 2.14: C_T(t) over the last period of `lunate-small` with the wake rolling up against
/// the frozen wake ("agreement is good"), as the largest difference on the peak |C_T|.
fn lunate_rollup() -> Anchor {
    let history = |set: &[String]| {
        let case = load("lunate-small", set);
        let recs = last_period(&case, &run(&case));
        recs.iter().map(|r| r.loads.ct).collect::<Vec<_>>()
    };
    let (frozen, rolled) = (history(&[]), history(&["wake.rollup=true".into()]));
    let peak = frozen.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = frozen
        .iter()
        .zip(&rolled)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / peak;
    Anchor::new(
        "lunate-small: C_T(t), roll-up against frozen wake (Fig. 2.14), max difference / peak",
        0.0,
        err,
        err,
        0.02,
    )
}

/// Chopra's (1976) large-amplitude heave as Section 2.11.2 runs it (`chopra-large`, wake
/// rolling up, 2 periods). Fig. 2.16 gives C_T (eq 2.108 with l = 2: Chopra's thrust on
/// rho U^2 c) only as a graph against the heave amplitude, higher at sigma = 0.2 than at 0.1;
/// Chapter 1 adds Chopra's conclusions: high efficiency at large amplitude, and a larger angle
/// of attack raises the thrust and lowers the efficiency. So C_T and the efficiency rise with
/// h (0.5, 1, 2 semi-chords at sigma = 0.2, alpha_0 = 0.24), C_T rises from sigma = 0.1 to
/// 0.2 (h = 1), and from alpha_0 = 0.12 to 0.24 C_T rises and the efficiency falls.
pub fn chopra_large() -> Vec<Anchor> {
    let at = |set: &str| {
        period_means(&load(
            "chopra-large",
            &["time.periods=2".into(), set.into()],
        ))
    };
    let by_h: Vec<Means> = ["motion.h=0.5", "motion.h=1", "motion.h=2"]
        .iter()
        .map(|s| at(s))
        .collect();
    let (slow, low_alpha) = (at("motion.omega=0.1"), at("motion.alpha_0=0.12"));
    let base = &by_h[1];
    vec![
        trend(
            "chopra-large: C_T rises with h = 0.5, 1, 2",
            &by_h.iter().map(|m| m.ct).collect::<Vec<_>>(),
            true,
        ),
        trend(
            "chopra-large: efficiency rises with h = 0.5, 1, 2",
            &by_h.iter().map(Means::efficiency).collect::<Vec<_>>(),
            true,
        ),
        trend(
            "chopra-large: C_T rises with sigma = 0.1, 0.2",
            &[slow.ct, base.ct],
            true,
        ),
        trend(
            "chopra-large: C_T rises with alpha_0 = 0.12, 0.24",
            &[low_alpha.ct, base.ct],
            true,
        ),
        trend(
            "chopra-large: efficiency falls with alpha_0 = 0.12, 0.24",
            &[low_alpha.efficiency(), base.efficiency()],
            false,
        ),
    ]
}

/// Recoil conservation (Section 3.3): after t_r the lateral-force and moment residuals, body
/// inertia included, on the peak hydrodynamic force (moments on force x l), for the
/// anguilliform swimmer of Table 3.1. Also returns the records for further checks.
pub fn recoil_balance() -> (Vec<Anchor>, Vec<StepRecord>) {
    let case = load("anguilliform-recoil", &[]);
    let recs = run(&case);
    let peak = recs
        .iter()
        .map(|r| r.loads.lift.hypot(r.loads.thrust))
        .fold(0.0, f64::max);
    let worst = |f: &dyn Fn(&StepRecord) -> f64| {
        recs.iter()
            .filter(|r| r.recoil.active)
            .map(|r| f(r).abs())
            .fold(0.0, f64::max)
            / peak
    };
    let z = worst(&|r| r.recoil.residual_z);
    let m = worst(&|r| r.recoil.residual_moment / case.body.l);
    let anchors = vec![
        Anchor::new(
            "recoil: max |Z-force residual| / peak force",
            0.0,
            z,
            z,
            1e-9,
        ),
        Anchor::new(
            "recoil: max |moment residual| / (peak force l)",
            0.0,
            m,
            m,
            1e-9,
        ),
    ];
    (anchors, recs)
}

/// Kelvin's theorem in a full run (roll-up, amalgamation, truncation, recoil): the total
/// circulation, bound plus free plus truncated, stays zero, on the scale of the largest bound
/// circulation of the run.
pub fn kelvin(name: &str, overrides: &[String]) -> Anchor {
    let recs = run(&load(name, overrides));
    let bound = |r: &StepRecord| r.loads.gamma.iter().sum::<f64>();
    let scale = recs.iter().map(|r| bound(r).abs()).fold(0.0, f64::max);
    let worst = recs
        .iter()
        .map(|r| (bound(r) + r.wake.circulation + r.wake.truncated_circulation).abs())
        .fold(0.0, f64::max)
        / scale;
    Anchor::new(
        format!("{name}: Kelvin, max |bound + wake + truncated circulation| / max |bound|"),
        0.0,
        worst,
        worst,
        1e-12,
    )
}

/// The momentum check (issue 16) on the built-in swimming cases at their defaults, as
/// (case, overrides): `pitch-heave` with its wake rolling up.
pub const MOMENTUM_CASES: [(&str, &[&str]); 5] = [
    ("saithe-2d", &[]),
    ("waving-small", &[]),
    ("anguilliform-recoil", &[]),
    ("eel-recoil", &[]),
    ("pitch-heave", &["wake.rollup=true"]),
];

/// The momentum check on a case: the mean thrust over the last period from the pressure jump
/// and suction against the same from the fluid impulse of all vorticity, bound and free (a
/// second method), within 2%; and the moment (its skin friction taken out) against the
/// angular impulse's, as the rms of their difference over the period on the rms moment,
/// within 2% (the issue asks 1% of the lateral force; for the moment it sets no figure).
pub fn momentum_check(name: &str, overrides: &[&str]) -> [Anchor; 2] {
    let set: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
    let case = load(name, &set);
    let recs = last_period(&case, &run(&case));
    let mean = |f: &dyn Fn(&StepRecord) -> f64| recs.iter().map(f).sum::<f64>() / recs.len() as f64;
    let what: Vec<&str> = std::iter::once(name)
        .chain(overrides.iter().copied())
        .collect();
    let what = what.join(" ");
    let inviscid = |r: &StepRecord| r.loads.moment - r.loads.drag_moment;
    let rms = mean(&|r| inviscid(r).powi(2)).sqrt();
    let rms_impulse = mean(&|r| r.loads.moment_impulse.powi(2)).sqrt();
    let apart = mean(&|r| (inviscid(r) - r.loads.moment_impulse).powi(2)).sqrt() / rms;
    [
        Anchor::relative(
            format!("{what}: mean thrust, pressure against impulse"),
            mean(&|r| r.loads.thrust_impulse),
            mean(&|r| r.loads.thrust),
            0.02,
        ),
        Anchor::new(
            format!("{what}: rms moment (friction out) against angular impulse's, rms apart / rms"),
            rms,
            rms_impulse,
            apart,
            0.02,
        ),
    ]
}

/// Theodorsen's function itself, against the tabulated C(k) (a check of the reference).
pub fn theodorsen_table() -> Vec<Anchor> {
    [
        (0.1, 0.8319, -0.1723),
        (0.5, 0.5979, -0.1507),
        (1.0, 0.5394, -0.1003),
    ]
    .into_iter()
    .map(|(k, re, im)| {
        let c = theodorsen(k);
        let err = (c - Complex::new(re, im)).norm();
        Anchor::new(format!("Theodorsen |C({k}) - table|"), re, c.re, err, 1e-4)
    })
    .collect()
}

/// The resolution of the Garrick anchor on `pitch-heave`: twice the case's in panels and
/// steps. The pressure thrust converges at first order from above: +1.3% here (+2.1% before
/// the shed vortex stood nearer the edge on cosine panels; issue 16's note).
pub const PITCH_HEAVE_GARRICK: [&str; 2] = ["body.N=80", "time.steps_per_period=320"];

/// A named group of anchors and the function that computes them.
type Group = (&'static str, fn() -> Vec<Anchor>);

/// The anchor groups of `undulate validate`, in table order.
const GROUPS: [Group; 22] = [
    ("Theodorsen", theodorsen_table),
    ("steady plate", || steady_plate(40)),
    ("first shed vortex", || {
        vec![first_shed_vortex(40), first_shed_vortex(80)]
    }),
    ("Wagner", || wagner(50, None)),
    ("pitch-heave", || pitch_heave(40)),
    ("pitch-heave pressure", || pitch_heave_pressure(160, 640)),
    ("Garrick", || vec![garrick(80)]),
    ("Garrick pitch-heave", || {
        garrick_power("pitch-heave", &PITCH_HEAVE_GARRICK.map(String::from))
    }),
    ("Garrick heave power", || {
        garrick_power("heave-garrick", &[])
    }),
    ("Wu waving-small", || wu(false)),
    ("Wu linear envelope", || wu(true)),
    ("lunate-small", lunate_small),
    ("chopra-large", chopra_large),
    ("recoil balance", || recoil_balance().0),
    ("momentum check", || {
        MOMENTUM_CASES
            .iter()
            .flat_map(|(name, set)| momentum_check(name, set))
            .collect()
    }),
    ("Kelvin", || {
        vec![kelvin("saithe-2d", &["time.periods=3".into()])]
    }),
    ("Blasius", || vec![super::viscous::blasius()]),
    (
        "oscillating stream",
        super::viscous::oscillating_stream_anchors,
    ),
    ("eel-beam", super::viscous::full_recoil_and_beam),
    ("Lighthill 1960", || {
        vec![super::elongated_body::lighthill_1960()]
    }),
    ("eel-ebt", || super::elongated_body::recoil_and_beam(4.0)),
    ("waving3d-ar20", super::large_aspect::against_2d),
];

/// The names of the anchor groups, for `undulate validate --group`.
pub fn group_names() -> Vec<&'static str> {
    GROUPS.iter().map(|g| g.0).collect()
}

/// Every anchor. A group that fails to run (a panic inside it) is one failed row naming it,
/// so `undulate validate` always prints its table.
pub fn all_anchors() -> Vec<Anchor> {
    run_groups(&GROUPS)
}

/// The anchors of the groups named in `names` (case-insensitive), in table order; `Err` names
/// the first unknown group.
pub fn anchors_of(names: &[String]) -> Result<Vec<Anchor>, String> {
    if let Some(bad) = names
        .iter()
        .find(|n| !GROUPS.iter().any(|g| g.0.eq_ignore_ascii_case(n)))
    {
        return Err(bad.clone());
    }
    let chosen: Vec<Group> = GROUPS
        .into_iter()
        .filter(|g| names.iter().any(|n| g.0.eq_ignore_ascii_case(n)))
        .collect();
    Ok(run_groups(&chosen))
}

fn run_groups(groups: &[Group]) -> Vec<Anchor> {
    groups
        .iter()
        .flat_map(|(name, group)| {
            std::panic::catch_unwind(group).unwrap_or_else(|e| {
                let why = e
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                vec![Anchor::new(
                    format!("{name}: failed to run ({why})"),
                    f64::NAN,
                    f64::NAN,
                    f64::INFINITY,
                    0.0,
                )]
            })
        })
        .collect()
}
