//! Validation anchors (DESIGN.md), each with its tolerance: `undulate validate` prints the same.

mod runs;

use runs::{assert_thrust_converged, thrust_means};
use undulate::validate::Anchor;
use undulate::validate::anchors::{
    chopra_large, first_shed_vortex, garrick, lunate_small, pitch_heave, pitch_heave_pressure,
    steady_plate, wagner, wagner_history, wu,
};
use undulate::validate::viscous::{blasius, full_recoil_and_beam, oscillating_stream_anchors};

fn check(anchors: &[Anchor]) {
    for a in anchors {
        println!(
            "{}: reference {:.6}, computed {:.6}, error {:.3e} (tolerance {:.1e})",
            a.name, a.reference, a.computed, a.error, a.tolerance
        );
    }
    let failed: Vec<&str> = anchors
        .iter()
        .filter(|a| !a.passed())
        .map(|a| a.name.as_str())
        .collect();
    assert!(failed.is_empty(), "failed: {failed:?}");
}

#[test]
fn steady_plate_circulation_distribution_and_suction() {
    check(&steady_plate(20));
    check(&steady_plate(80));
}

/// The body answers the vortex it sheds as the continuous plate does (1.8% off at N = 40
/// with the vortex where k alone puts it; a test that fails without the edge offset).
#[test]
fn first_shed_vortex_against_the_continuous_plate() {
    check(&[first_shed_vortex(40), first_shed_vortex(80)]);
}

#[test]
fn wagner_lift_growth() {
    check(&wagner(50, None));
}

/// Fig. 2.9: a finite spike at the first step (the impulsive start), then C_L/C_L(inf)
/// dropping towards Wagner's Phi(0+) = 0.5 before it rises.
#[test]
fn wagner_early_time() {
    let (_, ratio) = wagner_history(50, None);
    println!("first steps: {:?}", &ratio[..6]);
    assert!(ratio[0].is_finite() && ratio[0] > 2.0, "spike {}", ratio[0]);
    let early_min = ratio[1..25].iter().cloned().fold(f64::INFINITY, f64::min);
    assert!((early_min - 0.5).abs() < 0.05, "early minimum {early_min}");
}

#[test]
fn pitch_heave_lift() {
    check(&pitch_heave(40));
}

/// Fig. 2.13 at N = 160, T/dt = 640: the error is first order in the panel size near the
/// leading edge (eq 2.36's Gamma_j / (Delta l)_j) and needs U dt small against the chord near
/// the trailing edge; the default N = 40, T/dt = 160 is 9% (see the convergence test).
#[test]
fn pitch_heave_pressure_distribution() {
    check(&pitch_heave_pressure(160, 640));
}

#[test]
fn heaving_plate_mean_thrust() {
    check(&[garrick(80)]);
}

/// Convergence in panels. Wagner: at a fixed dt = 0.02 the solution converges as N = 10, 20,
/// 40, 80, 160 (the changes between successive N shrink); along dt = l/(N U) (eq 2.93) the
/// error against Wagner converges at first order, more than halving per doubling of N, to
/// below 5e-4 at N = 160 (3.5e-3, 1.6e-3, 7.3e-4, 3.3e-4 for N = 20 to 160). It was 2.5e-4 to
/// 3.6e-4 at every N before the shed vortex stood nearer the edge on cosine panels (issue
/// 16): the body's weak answer to it, -0.58 / N along this line, cancelled the shedding's own
/// first-order error in dt, and the test asserted that cancellation. Pitch-heave: the lift
/// amplitude error falls for N = 10, 20, 40, 80; the pressure error for N = 40, 80, 160 with
/// T/dt = 4N.
#[test]
fn convergence_in_panels() {
    let at_s2 = |n, dt| {
        let (t, ratio) = wagner_history(n, dt);
        ratio[t.iter().position(|&t| t >= 1.0 - 1e-9).unwrap()]
    };
    let fixed: Vec<f64> = [10, 20, 40, 80, 160]
        .iter()
        .map(|&n| at_s2(n, Some(0.02)))
        .collect();
    let changes: Vec<f64> = fixed.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    println!(
        "Wagner C_L/C_L(inf) at s = 2, dt = 0.02, N = 10..160: {fixed:.5?}; changes {changes:?}"
    );
    let wagner_err = |n| wagner(n, None).iter().map(|a| a.error).fold(0.0, f64::max);
    let ns = [20, 40, 80, 160];
    let w: Vec<f64> = ns.iter().map(|&n| wagner_err(n)).collect();
    println!(
        "Wagner max error along dt = l/NU: N=10: {:.5}, N={ns:?}: {w:.5?}",
        wagner_err(10)
    );
    let ns = [10, 20, 40, 80];
    let lift: Vec<f64> = ns.iter().map(|&n| pitch_heave(n)[0].error).collect();
    println!("pitch-heave C_L amplitude error: N={ns:?}: {lift:.5?}");
    let dp = |n, spp| {
        pitch_heave_pressure(n, spp)
            .iter()
            .map(|a| a.error)
            .fold(0.0, f64::max)
    };
    let dp_err: Vec<f64> = [(40, 160), (80, 320), (160, 640)]
        .iter()
        .map(|&(n, spp)| dp(n, spp))
        .collect();
    println!("pitch-heave dp error, (N, T/dt) = (40, 160), (80, 320), (160, 640): {dp_err:.4?}");
    assert!(
        w.windows(2).all(|p| p[1] < p[0] / 1.8) && w[w.len() - 1] < 5e-4,
        "Wagner error along dt = l/NU: {w:?}"
    );
    for e in [&changes, &lift, &dp_err] {
        assert!(e.windows(2).all(|p| p[1] < p[0]), "not decreasing: {e:?}");
    }
}

#[test]
fn boundary_layer_through_the_pipeline() {
    let mut anchors = vec![blasius()];
    anchors.extend(oscillating_stream_anchors());
    check(&anchors);
}

#[test]
fn full_recoil_and_beam_free_ends() {
    check(&full_recoil_and_beam());
}

/// Kelvin's theorem through roll-up, amalgamation and the recoil (saithe-2d) and through the
/// full recoil with the boundary layer (eel-recoil).
#[test]
fn kelvin_total_circulation_stays_zero() {
    check(&[
        undulate::validate::anchors::kelvin("saithe-2d", &["time.periods=3".into()]),
        undulate::validate::anchors::kelvin("eel-recoil", &["time.periods=3".into()]),
    ]);
}

/// Garrick (1936): the pitching and heaving plate of `pitch-heave` (frozen wake) and the
/// heaving plate, in the small-amplitude limit: mean thrust, input power and Froude
/// efficiency.
#[test]
fn garrick_thrust_power_and_efficiency() {
    use undulate::validate::anchors::{PITCH_HEAVE_GARRICK, garrick_power};
    let mut all = garrick_power("pitch-heave", &PITCH_HEAVE_GARRICK.map(String::from));
    all.extend(garrick_power("heave-garrick", &[]));
    check(&all);
}

/// The momentum check (issue 16): on the built-in swimming cases at their defaults the mean
/// thrust from the pressure jump and suction is within 2% of the fluid impulse's, and the
/// moment (skin friction out) within 2% rms of the angular impulse's: 0.52% on saithe-2d,
/// 0.53% on eel-recoil and 0.67% on `pitch-heave` with a rolling-up wake (1.80% at the
/// thesis' 40 panels and 160 steps; there 2.3% with the trailing edge's path for the shed
/// vortex and the Euler roll-up, 7.9% with the sheet and Euler).
#[test]
fn pressure_thrust_agrees_with_the_fluid_impulse() {
    use undulate::validate::anchors::{MOMENTUM_CASES, momentum_check};
    let swimmers: Vec<_> = MOMENTUM_CASES
        .iter()
        .flat_map(|(name, set)| momentum_check(name, set))
        .collect();
    check(&swimmers);
}

/// Issue 16 on `pitch-heave`, with its frozen wake and with the wake rolling up: refining
/// (N, T/dt) = (80, 320), (160, 640), (320, 1280), the last period's mean thrust from the
/// pressure jump and from the fluid impulse converge to limits within 0.5% of each other, and
/// the default (160, 640) is within 1% of both, its two figures within 2%. At the thesis'
/// (40, 160), the default before, the pressure thrust was 2.2% high in both wakes: the
/// lumped-vortex trailing edge's first-order error in the step, which falls only as the
/// panels and the step are refined together (README, issue 16).
#[test]
fn pitch_heave_thrust_is_converged_at_the_default() {
    let grid = [(80, 320), (160, 640), (320, 1280)];
    for (wake, set) in [
        ("frozen", &[][..]),
        ("rolling up", &["wake.rollup=true"][..]),
    ] {
        let name = format!("pitch-heave, wake {wake}");
        assert_thrust_converged(&name, &thrust_means("pitch-heave", &grid, set), 1);
    }
}

/// Wu (1961), uniform envelope: `waving-small`'s mean thrust and input power within 3% of the
/// small-amplitude waving plate (issue 16), in the small-amplitude limit: +0.44% and +0.50%
/// on the case's cosine panels (+4.2% and +5.3% on uniform panels).
#[test]
fn wu_waving_plate_uniform_envelope() {
    check(&wu(false));
}

/// Wu (1961), linear envelope (zero at the nose, 0.05 at the tail): mean thrust and input
/// power within 3% (issue 16): +0.40% and +0.35% (uniform panels: +5.7%, +6.6%).
#[test]
fn wu_waving_plate_linear_envelope() {
    check(&wu(true));
}

/// Section 2.11.1: `lunate-small` against Lighthill's (Garrick's) linear theory and the trends
/// of Fig. 2.15 in frequency and feathering.
#[test]
fn lunate_small_against_lighthill() {
    check(&lunate_small());
}

/// Section 2.11.2: `chopra-large`, the trends of Fig. 2.16 and of Chopra's conclusions.
#[test]
fn chopra_large_trends() {
    check(&chopra_large());
}

/// Truncation (issue 16): with the wake cut 3 l behind the trailing edge (`pitch-heave`,
/// rolling up, at the thesis' 40 panels and 160 steps a period; about a period of vortices
/// kept), the dropped vortices' impulse keeps being counted, so the bookkeeping adds nothing
/// to the difference between the pressure and the impulse thrust that the method leaves at
/// this step (1.8%, 1.2%, 0.7% of the impulse thrust at T/dt = 160, 320, 640 untruncated). Cut, the difference over the last period is
/// 1.14 times the untruncated one (the thrust itself 8% lower); without the bookkeeping every
/// drop is an impulse jump and the figures are 99.9% apart, 50 times it.
/// Kelvin's sum with the dropped circulation stays zero.
#[test]
fn truncation_keeps_the_impulse_and_the_circulation_it_drops() {
    use undulate::validate::anchors::{kelvin, momentum_check};
    let set = [
        "body.N=40",
        "time.steps_per_period=160",
        "wake.rollup=true",
        "wake.D_T=3.0",
    ];
    let case = undulate::case::Case::load("pitch-heave", &set.map(String::from)).unwrap();
    let recs = undulate::sim::run_collect(&case).unwrap();
    let dropped = recs.last().unwrap().wake.truncated_circulation;
    println!("circulation dropped by the end: {dropped:.3e}");
    assert!(dropped.abs() > 1e-3, "the run truncates");
    let apart = |set: &[&str]| {
        let [two_ways, _] = momentum_check("pitch-heave", set);
        println!("{}: error {:.3e}", two_ways.name, two_ways.error);
        two_ways.computed - two_ways.reference
    };
    let (cut, whole) = (apart(&set), apart(&set[..3]));
    println!("pressure - impulse thrust: {cut:.4e} cut, {whole:.4e} whole");
    assert!(
        (cut - whole).abs() <= 0.2 * whole.abs(),
        "{cut:e} against {whole:e}"
    );
    check(&[kelvin("pitch-heave", &set.map(String::from))]);
}
