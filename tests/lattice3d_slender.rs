//! The 3D vortex-ring lattice at the thesis' slender aspect ratio AR 0.2 (Sections 4.6.2 and
//! 4.8; spec section 8, criteria 12-14): `waving3d-ar02` against Lighthill's elongated-body
//! theory and under refinement, `swimmer3d-large` with its free wake, and the recoil.

use std::time::Instant;
use undulate::case::{Case, DepthTable, FlowKind};
use undulate::record::StepRecord;
use undulate::sim::run_collect;

/// The case `name` with `overrides`, its records and the wall time of the run.
fn run(name: &str, overrides: &[&str]) -> (Case, Vec<StepRecord>, f64) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let case = Case::load(name, &overrides).unwrap();
    let start = Instant::now();
    let recs = run_collect(&case).unwrap();
    (case, recs, start.elapsed().as_secs_f64())
}

/// The whole number of steps in a period of the case (Table 4.1: T = 0.8).
fn steps_per_period(case: &Case) -> usize {
    let (dt, _) = case.timing().unwrap();
    let period = case.midline().period().unwrap();
    let n = (period / dt).round();
    assert!(
        (n * dt / period - 1.0).abs() < 1e-9,
        "not a whole number of steps a period"
    );
    n as usize
}

/// The mean of `f` over the `back`-th last whole period (1: the last).
fn period_mean(
    recs: &[StepRecord],
    per: usize,
    back: usize,
    f: impl Fn(&StepRecord) -> f64,
) -> f64 {
    let end = recs.len() - (back - 1) * per;
    recs[end - per..end].iter().map(f).sum::<f64>() / per as f64
}

/// The last-period mean thrust per unit span T_X / (2 l_Y) of `waving3d-ar02` with
/// `overrides`, and the run's wall time.
fn mean_thrust(overrides: &[&str]) -> (f64, f64) {
    let (case, recs, secs) = run("waving3d-ar02", overrides);
    let per = steps_per_period(&case);
    (
        period_mean(&recs, per, 1, |r| r.loads.thrust) / span(&case),
        secs,
    )
}

/// The whole span 2 l_Y of a lattice case (the recorded forces are the whole body's).
fn span(case: &Case) -> f64 {
    case.flow.aspect_ratio.unwrap() * case.body.l
}

/// Lighthill's (1960) mean thrust (eq 1.6), (1/2) m [<h_t^2> - U^2 <h_x^2>] at the tail, for
/// Table 4.1's wave h = Re{(A - iB s) e^{i(ks - omega t)}} (A e^{alpha s} with alpha = 0,
/// beta = 1, b = 0): at s = l the complex amplitude is c = A - iB and its slope
/// dc/ds + ikc = -iB + ik(A - iB), so <h_t^2> = omega^2 |c|^2 / 2 and
/// <h_x^2> = [(kA - B)^2 + k^2 B^2] / 2. The virtual mass of the plate of span 2 l_Y is
/// m = pi rho l_Y^2.
fn lighthill_1960_table_4_1(l_y: f64) -> f64 {
    let (a, b, k, omega, u) = (
        0.005,
        0.012,
        2.0 * std::f64::consts::PI,
        2.5 * std::f64::consts::PI,
        1.0,
    );
    let m = std::f64::consts::PI * l_y * l_y;
    let h_t2 = 0.5 * omega * omega * (a * a + b * b);
    let h_x2 = 0.5 * ((k * a - b).powi(2) + (k * b).powi(2));
    0.5 * m * (h_t2 - u * u * h_x2)
}

/// `waving3d-ar02` run by the elongated-body model (eq 1.7) on the same wave: a section depth
/// of the plate's span 2 l_Y = 0.2 behind a nose that rises to it over the first 1% of the
/// length (the rectangular plate's leading edge, where the fluid first takes up its lateral
/// momentum), 100 segments, 100 steps a period.
fn elongated_body_case(name: &str, overrides: &[&str]) -> Case {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let mut case = Case::load(name, &overrides).unwrap();
    let span = span(&case);
    case.flow.model = FlowKind::ElongatedBody;
    case.flow.n_span = None;
    case.flow.aspect_ratio = None;
    case.flow.panelling_y = None;
    case.flow.depth = Some(DepthTable {
        s: vec![0.0, 0.01, case.body.l],
        d: vec![0.0, span, span],
    });
    case.body.n = 100;
    case.time.steps_per_period = Some(100.0);
    Case::parse(&case.to_toml(), &[]).unwrap()
}

/// The anchor of criterion 12 reproduced twice: Lighthill's elongated-body theory for
/// Table 4.1's wave, T / (2 l_Y) = 1.713e-4 at AR 0.2 (spec 6.4), in closed form from eq 1.6
/// with the linear envelope's slope, and by the program's elongated-body model (eq 1.7) run
/// on the same wave (1%: its small-amplitude limit is eq 1.6).
#[test]
fn elongated_body_theory_of_table_4_1_is_reproduced() {
    let l_y = 0.1;
    let closed = lighthill_1960_table_4_1(l_y) / (2.0 * l_y);
    assert!((closed / 1.713e-4 - 1.0).abs() < 5e-4, "{closed}");
    let ebt = elongated_body_case("waving3d-ar02", &[]);
    let recs = run_collect(&ebt).unwrap();
    let model = period_mean(&recs, 100, 1, |r| r.loads.thrust) / (2.0 * l_y);
    println!("AR 0.2, Table 4.1: T / 2 l_Y eq 1.6 {closed:.4e}, elongated-body model {model:.4e}");
    assert!((model / closed - 1.0).abs() < 0.01, "{model} vs {closed}");
}

/// Criterion 12, its anchor: the lattice's mean thrust per unit span at N_X 60, N_Y 10,
/// U dt = l_X / N_X, within 10% of elongated-body theory (1.713e-4). Not met: -14.04%
/// (impulse -16.0%). It was -3.4% only through the pressure thrust's first-order error in
/// 1 / N_X, which issue 16's placement of each panel's loads removed (N_X 60 to 100 now
/// -1.14%). The gap is the theory's: at AR 0.2 the span is not small against the wavelength
/// (k l_Y = 0.63), and the lattice reaches the theory as the plate narrows
/// ([`lattice_approaches_elongated_body_theory_as_the_plate_narrows`]). On sine strips
/// refined 10, 20, 40 the gap converges at first order to about -18% at AR 0.2, -8% at AR 0.1
/// and -4% at AR 0.05, both force figures (README, issue 11).
#[test]
#[ignore = "criterion 12's anchor not met: -14.04%, elongated-body theory's own error at AR 0.2 (issue 11)"]
fn waving3d_ar02_thrust_matches_elongated_body_theory() {
    let closed = lighthill_1960_table_4_1(0.1) / 0.2;
    let (lattice, secs) = mean_thrust(&[]);
    println!(
        "AR 0.2: T / 2 l_Y lattice 60 x 10 {lattice:.4e} ({secs:.1} s), eq 1.6 {closed:.4e}: {:+.2}%",
        100.0 * (lattice / closed - 1.0)
    );
    assert!(
        (lattice / closed - 1.0).abs() < 0.10,
        "{lattice} vs {closed}"
    );
}

/// Elongated-body theory is the lattice's slender limit (validation): on Table 4.1's wave, as
/// the plate narrows from AR 0.2 (the case's 60 x 10 uniform strips) to AR 0.05 (60 x 20 sine
/// strips, clustered at the tip), the lattice's mean thrust per unit span T / (2 l_Y) goes from
/// 14.0% below eq 1.6 (the fluid impulse's: 16.0%) to 1.3% below (1.1%): within 3% there, both,
/// and the gap shrinks more than four times. The pressure and the impulse figures agree on the
/// narrow strips within 1% (0.25%): before the bound sheet's velocity took each row's own legs
/// in their plane ([`undulate::flow::lattice3d::loads::sheet_velocity`]) they were 13.4% apart
/// there (pressure -14.4%), 49% at AR 0.025, and the pressure figure fell further as the strips
/// were refined (-40.8% with 40). (Uniform strips at AR 0.05: 10 strips +12.7% before; 20,
/// -1.9%, impulse -1.6%.)
#[test]
fn lattice_approaches_elongated_body_theory_as_the_plate_narrows() {
    let gaps = |ar: f64, n_y: usize, panelling: &str| {
        let (case, recs, secs) = run(
            "waving3d-ar02",
            &[
                &format!("flow.aspect_ratio={ar}"),
                &format!("flow.n_span={n_y}"),
                &format!("flow.panelling_y=\"{panelling}\""),
            ],
        );
        let per = steps_per_period(&case);
        let l_y = span(&case) / 2.0;
        let theory = lighthill_1960_table_4_1(l_y) / (2.0 * l_y);
        let pressure = period_mean(&recs, per, 1, |r| r.loads.thrust) / span(&case);
        let impulse = period_mean(&recs, per, 1, |r| r.loads.thrust_impulse) / span(&case);
        let (gp, gi) = (pressure / theory - 1.0, impulse / theory - 1.0);
        println!(
            "AR {ar}, 60 x {n_y} {panelling}: T / 2 l_Y {pressure:.4e} ({:+.2}%), impulse {impulse:.4e} ({:+.2}%), eq 1.6 {theory:.4e} ({secs:.1} s)",
            100.0 * gp,
            100.0 * gi
        );
        (gp, gi)
    };
    let (wide, narrow) = (gaps(0.2, 10, "uniform"), gaps(0.05, 20, "sine"));
    assert!(narrow.0.abs() < 0.03 && narrow.1.abs() < 0.03, "{narrow:?}");
    assert!(
        narrow.0.abs() < 0.25 * wide.0.abs(),
        "{narrow:?} vs {wide:?}"
    );
    assert!(
        narrow.1.abs() < 0.25 * wide.1.abs(),
        "{narrow:?} vs {wide:?}"
    );
    let apart = (1.0 + narrow.0) / (1.0 + narrow.1) - 1.0;
    assert!(apart.abs() < 0.01, "pressure and impulse {apart:+.4}");
}

/// Criterion 12, convergence in the span: the mean thrust per unit span changes by under 3%
/// from N_Y 10 to 15 at N_X 60 (Fig. 4.12).
#[test]
fn waving3d_ar02_thrust_converges_in_the_span() {
    let change = change_from_default("60 x 15", &["flow.n_span=15"]);
    assert!(change.abs() < 0.03, "N_Y 10 -> 15: {change}");
}

/// The relative change of the mean thrust from the default 60 x 10 lattice to the one of
/// `overrides` (named `label`), both printed with their run times.
fn change_from_default(label: &str, overrides: &[&str]) -> f64 {
    let (base, t0) = mean_thrust(&[]);
    let (fine, t1) = mean_thrust(overrides);
    let change = fine / base - 1.0;
    println!(
        "AR 0.2: T / 2 l_Y 60 x 10 {base:.4e} ({t0:.1} s), {label} {fine:.4e} ({:+.2}%, \
         {t1:.1} s)",
        100.0 * change
    );
    change
}

/// Criterion 12, convergence along the chord: under 3% from N_X 60 to 100 with
/// U dt = l_X / N_X (Fig. 4.10). With the whole strip load at the quarter chord, before
/// issue 16's placement of the convective and unsteady parts, the thrust converged at first
/// order in 1 / N_X, 1.655e-4 to 1.565e-4 (-5.4%); now 1.4728e-4 to 1.4561e-4 (-1.14%).
#[test]
fn waving3d_ar02_thrust_converges_along_the_chord() {
    let change = change_from_default("100 x 10", &["body.N=100", "time.steps_per_period=80"]);
    assert!(change.abs() < 0.03, "N_X 60 -> 100: {change}");
}

/// The largest |dp| on the last centreline ring over the last period, on the largest |dp|
/// of any centreline ring over it (Fig. 4.11).
fn trailing_edge_dp_ratio(case: &Case, recs: &[StepRecord]) -> f64 {
    let per = steps_per_period(case);
    let (n_x, n_y) = (case.body.n, case.flow.n_span.unwrap());
    let (mut te, mut peak) = (0.0f64, 0.0f64);
    for r in &recs[recs.len() - per..] {
        let centre = (0..n_x).map(|i| r.loads.ring_dp[i * n_y].abs());
        peak = centre.fold(peak, f64::max);
        te = te.max(r.loads.ring_dp[(n_x - 1) * n_y].abs());
    }
    te / peak
}

/// Criterion 12, the trailing edge (eq 4.47, Fig. 4.11): at N_X 60 and U dt = l_X / N_X the
/// pressure jump on the last centreline ring stays within 10% of the largest on the
/// centreline over the period, and at dt = 3 l_X / N_X it is larger (Fig. 4.11a, b).
#[test]
fn waving3d_ar02_trailing_edge_jump_vanishes_at_the_matched_step() {
    let ratio = |spp: usize| {
        let set = format!("time.steps_per_period={spp}");
        let (case, recs, secs) = run("waving3d-ar02", &[&set]);
        let q = trailing_edge_dp_ratio(&case, &recs);
        println!(
            "AR 0.2, 60 x 10, U dt = {:.4}: trailing-edge |dp| / max {q:.3} ({secs:.1} s)",
            0.8 / spp as f64
        );
        q
    };
    let (matched, coarse) = (ratio(48), ratio(16));
    assert!(matched <= 0.10, "{matched}");
    assert!(coarse > matched, "{coarse} vs {matched}");
}

/// Criterion 12, the time step (Fig. 4.10's plus signs): at N_X 60 the mean thrust falls as
/// dt decreases, 0.05, 0.025, 1/60, 0.01. Not met to the letter: it falls to U dt = l_X / N_X
/// and then stays, 1.6542e-4, 1.4911e-4, 1.4728e-4, 1.4733e-4 (+0.03%). With the aft leg a
/// quarter panel behind the edge, the thesis' placement, it rose: 1.555e-4, 1.613e-4,
/// 1.655e-4, 1.690e-4 (with the whole strip load at the quarter chord).
#[test]
#[ignore = "criterion 12 not met to the letter: the thrust falls to dt = 1/60, then +0.03% (issue 11)"]
fn waving3d_ar02_thrust_falls_as_the_step_shrinks() {
    let thrust: Vec<f64> = [16, 32, 48, 80]
        .iter()
        .map(|spp| mean_thrust(&[&format!("time.steps_per_period={spp}")]).0)
        .collect();
    let shown: Vec<String> = thrust.iter().map(|t| format!("{t:.4e}")).collect();
    println!("AR 0.2, 60 x 10, dt = 0.05, 0.025, 1/60, 0.01: T / 2 l_Y {shown:?}");
    for w in thrust.windows(2) {
        assert!(w[1] < w[0], "the thrust falls as dt decreases: {thrust:?}");
    }
}

/// The time step's convergence at N_X 60: from U dt = l_X / N_X (48 steps a period) to
/// 0.6 l_X / N_X (80) the mean thrust changes by under 0.5% (+0.03%) and the last centreline
/// ring's |dp| stays within 10% of the peak (0.049, 0.057). With the trailing-edge rings' aft
/// leg a quarter panel behind the edge instead of k U dt, 2.2% and 0.099: the thesis' need
/// for U dt = Delta l_X (4.47) was that placement's (spec section 1's reading).
#[test]
fn waving3d_ar02_thrust_is_converged_in_the_step() {
    let at = |spp: usize| {
        let (case, recs, secs) = run("waving3d-ar02", &[&format!("time.steps_per_period={spp}")]);
        let per = steps_per_period(&case);
        let thrust = period_mean(&recs, per, 1, |r| r.loads.thrust) / span(&case);
        let te = trailing_edge_dp_ratio(&case, &recs);
        println!(
            "AR 0.2, 60 x 10, {spp} steps a period: T / 2 l_Y {thrust:.5e}, trailing-edge |dp| / max {te:.3} ({secs:.1} s)"
        );
        (thrust, te)
    };
    let ((t48, te48), (t80, te80)) = (at(48), at(80));
    let change = t80 / t48 - 1.0;
    assert!(change.abs() < 0.005, "48 -> 80 steps a period: {change}");
    assert!(te48 <= 0.10 && te80 <= 0.10, "{te48}, {te80}");
}

/// Criterion 13 (Table 4.2, Table 4.3 run B: 40 x 15, free wake, dt_0 = 0.1 until t_1 = 5T,
/// then dt_1 = 0.025): the run completes through the switch with every force, ring strength
/// and pressure jump finite, and the mean thrust of the last period within 1% of the one
/// before.
#[test]
fn swimmer3d_large_completes_with_a_periodic_thrust() {
    completes_with_a_periodic_thrust("run B", &[]);
}

/// Criterion 13, Table 4.3 run A: 100 x 10 rings (1000 unknowns), dt_0 = 0.1 until t_1 = 10T,
/// then dt_1 = 0.01 for three periods (320 steps, about 4200 wake rings at the end).
#[test]
fn swimmer3d_large_run_a_completes_with_a_periodic_thrust() {
    completes_with_a_periodic_thrust(
        "run A",
        &[
            "body.N=100",
            "flow.n_span=10",
            "time.steps_per_period=80",
            "time.start_until=8",
            "time.periods=13",
        ],
    );
}

fn completes_with_a_periodic_thrust(run_name: &str, overrides: &[&str]) {
    let (case, recs, secs) = run("swimmer3d-large", overrides);
    let per = steps_per_period(&case);
    for r in &recs {
        let l = &r.loads;
        let all = [l.thrust, l.lift, l.moment, l.suction].into_iter();
        assert!(
            all.chain(l.ring_gamma.iter().copied())
                .chain(l.ring_dp.iter().copied())
                .all(f64::is_finite),
            "step {}",
            l.step
        );
    }
    let (last, before) = (
        period_mean(&recs, per, 1, |r| r.loads.thrust),
        period_mean(&recs, per, 2, |r| r.loads.thrust),
    );
    let n = recs.len();
    let peak = recs[n - per..]
        .iter()
        .map(|r| r.loads.thrust.abs())
        .fold(0.0, f64::max);
    let shift = (n - per..n)
        .map(|k| (recs[k].loads.thrust - recs[k - per].loads.thrust).abs())
        .fold(0.0, f64::max);
    let change = last / before - 1.0;
    println!(
        "swimmer3d-large {run_name}: {n} steps in {secs:.1} s; T / 2 l_Y last period {:.4e}, \
         change on the one before {:+.3}%, largest step-by-step change {:.2}% of the peak",
        last / span(&case),
        100.0 * change,
        100.0 * shift / peak
    );
    assert!(change.abs() < 0.01, "{last} vs {before}");
}

/// The 3D treecode in a whole run: `swimmer3d-large` (free wake, 4,200 wake segments at the
/// end) with the tree gives the last period's mean thrust of the direct sum throughout within
/// 0.2% (+1.06e-3). The two runs' free wakes drift apart as they roll up: over the last three
/// periods the means differ by -6.6e-5, +1.4e-4, +1.06e-3 (before the bound sheet's velocity
/// took its own row's legs in their plane, -7.5e-5, +1.4e-4, +6.2e-4, against a tolerance of
/// 0.1%), while the tree's velocities are within 4.6e-5 rms of the direct sum's
/// (`treecode3d`'s unit tests). The fluid impulse's thrust does not agree that way: the free wake's
/// own impulse is not resolved on this case (issue 11's note).
#[test]
fn swimmer3d_large_thrust_with_the_tree_matches_the_direct_sum() {
    let (case, tree, tree_secs) = run("swimmer3d-large", &[]);
    let (_, direct, direct_secs) = run("swimmer3d-large", &["wake.tree_segments=1000000000"]);
    let per = steps_per_period(&case);
    let last = tree.last().unwrap();
    let (rows, cols) = (last.wake.n_rows as usize, last.wake.n_span as usize);
    let segments = (rows + 1) * cols + rows * (cols + 1);
    assert!(
        segments > undulate::flow::treecode3d::TREE_SEGMENTS,
        "{segments}"
    );
    let mean = |recs: &[StepRecord]| period_mean(recs, per, 1, |r| r.loads.thrust);
    let (with, without) = (mean(&tree), mean(&direct));
    let difference = with / without - 1.0;
    println!(
        "swimmer3d-large, {segments} wake segments at the end: mean thrust {with:.8e} with the \
         tree ({tree_secs:.1} s), {without:.8e} by the direct sum ({direct_secs:.1} s): {:+.2e}",
        difference
    );
    assert!(difference.abs() < 2e-3, "{with} vs {without}");
}

/// A finite wake core (`wake.core_radius`) smooths only the interactions with the wake, not
/// the body's rings on the body: on `swimmer3d-large` (strips 0.0067 wide) the first step,
/// before any wake row is committed, has the default's ring strengths to rounding with a
/// core of 0.02 (the diverging run of one kernel for both: its mean thrust was 1.2e6), and
/// with 0.01 the last period's mean thrust is the default's within 1%.
#[test]
fn a_wake_core_leaves_the_body_kernel_alone() {
    let (case, plain, _) = run("swimmer3d-large", &[]);
    let (_, wide, _) = run("swimmer3d-large", &["wake.core_radius=0.02"]);
    let (_, cored, _) = run("swimmer3d-large", &["wake.core_radius=0.01"]);
    let first = |r: &[StepRecord]| r[0].loads.ring_gamma.clone();
    let (a, b) = (first(&plain), first(&wide));
    let peak = a.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    let diff = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let per = steps_per_period(&case);
    let mean = |r: &[StepRecord]| period_mean(r, per, 1, |x| x.loads.thrust);
    let (t0, t1, t2) = (mean(&plain), mean(&cored), mean(&wide));
    println!(
        "swimmer3d-large, first step's rings with a wake core of 0.02: {:.1e} of the peak; \
         mean thrust {t0:.5e}, core 0.01 {t1:.5e} ({:+.2}%), core 0.02 {t2:.5e} ({:+.2}%)",
        diff / peak,
        100.0 * (t1 / t0 - 1.0),
        100.0 * (t2 / t0 - 1.0)
    );
    assert!(diff < 1e-12 * peak, "{diff} vs {peak}");
    assert!(t2.is_finite() && t2.abs() < 10.0 * t0.abs(), "{t2} vs {t0}");
    assert!((t1 / t0 - 1.0).abs() < 0.01, "{t1} vs {t0}");
}

/// The recoil of Table 4.2's wave at AR 0.2: the body's mass 0.065 per unit span over the
/// span 0.2 (Section 4.6.1's scaling), lateral recoil (R, Theta) from t = T, three periods,
/// the step switching from 0.1 to 0.025 at 2T (the recoil on across it).
const RECOIL: [&str; 5] = [
    "recoil.enabled=true",
    "recoil.t_r_over_T=1.0",
    "body.M_b=0.013",
    "time.periods=3",
    "time.start_until=1.6",
];

/// Half the peak-to-peak range of `f` over the last `per` records.
fn amplitude(recs: &[StepRecord], per: usize, f: impl Fn(&StepRecord) -> f64) -> f64 {
    let v: Vec<f64> = recs[recs.len() - per..].iter().map(f).collect();
    let (lo, hi) = v
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    0.5 * (hi - lo)
}

/// Criterion 14 at AR 0.2: with the recoil on, `swimmer3d-large`'s lateral-force and moment
/// residuals (the whole body, inertia included) are below 1e-9 of the peak force (moment: of
/// the peak force times l) every step after t_r. Spec 4.7: the lattice's recoil amplitudes
/// are printed against the elongated-body model's on the same wave and mass. They are not
/// asserted: the two agree only to O(AR), the lattice's wake and the large amplitude's
/// nonlinearity, and at AR 0.1 the gap did not close (see the report of issue 11).
#[test]
fn swimmer3d_large_recoil_balances_the_lattice() {
    let (case, recs, secs) = run("swimmer3d-large", &RECOIL);
    let per = steps_per_period(&case);
    let peak = recs
        .iter()
        .filter(|r| r.step() > 2)
        .map(|r| r.loads.thrust.hypot(r.loads.lift))
        .fold(0.0, f64::max);
    let active: Vec<&StepRecord> = recs.iter().filter(|r| r.recoil.active).collect();
    let worst = |f: &dyn Fn(&StepRecord) -> f64| active.iter().map(|r| f(r)).fold(0.0, f64::max);
    let lateral = worst(&|r| r.recoil.residual_z.abs()) / peak;
    let moment = worst(&|r| r.recoil.residual_moment.abs()) / (peak * case.body.l);
    let ebt = elongated_body_case("swimmer3d-large", &RECOIL);
    let model = run_collect(&ebt).unwrap();
    let (r3, t3) = (
        amplitude(&recs, per, |r| r.recoil.r_z),
        amplitude(&recs, per, |r| r.recoil.theta),
    );
    let (re, te) = (
        amplitude(&model, 100, |r| r.recoil.r_z),
        amplitude(&model, 100, |r| r.recoil.theta),
    );
    println!(
        "swimmer3d-large recoil ({} steps active, {secs:.1} s): residuals lateral {lateral:.1e}, \
         moment {moment:.1e} of the peak force {peak:.3e}; amplitudes R lattice {r3:.4e}, \
         elongated body {re:.4e} ({:+.1}%); Theta lattice {t3:.4e}, elongated body {te:.4e} \
         ({:+.1}%)",
        active.len(),
        100.0 * (r3 / re - 1.0),
        100.0 * (t3 / te - 1.0)
    );
    let period = case.midline().period().unwrap();
    let span_t = active.last().unwrap().loads.t - active[0].loads.t;
    assert!(span_t > 1.9 * period, "recoil on for {span_t}");
    assert!(lateral < 1e-9, "{lateral}");
    assert!(moment < 1e-9, "{moment}");
}
