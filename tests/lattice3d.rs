//! The 3D vortex-ring lattice through the runner, on its built-in cases (spec section 8,
//! criteria 8 and 9).

use undulate::case::Case;
use undulate::sim::Simulation;

/// The recorded lift and thrust coefficients of every step of a case.
fn run(name: &str, overrides: &[&str]) -> (Vec<f64>, Vec<f64>, f64) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let case = Case::load(name, &overrides).unwrap();
    let mut sim = Simulation::new(&case).unwrap();
    let start = std::time::Instant::now();
    let (mut cl, mut ct) = (Vec::new(), Vec::new());
    for _ in 0..sim.steps {
        let rec = sim.advance().unwrap();
        cl.push(rec.loads.cl);
        ct.push(rec.loads.ct);
    }
    (cl, ct, start.elapsed().as_secs_f64())
}

/// `impulsive3d` (AR 4, 8 x 8 half, free wake) reaches the steady lift of the same lattice
/// (`plate3d-steady` at the same panels) within 1% by 40 half-chords travelled (criterion 8).
#[test]
fn impulsive_start_reaches_the_steady_lattice_lift() {
    let (steady, _, _) = run(
        "plate3d-steady",
        &["body.N=8", "flow.n_span=8", "flow.panelling_y=\"uniform\""],
    );
    let (cl, _, secs) = run("impulsive3d", &[]);
    let last = *cl.last().unwrap();
    let err = last / steady[0] - 1.0;
    println!(
        "impulsive3d: C_L at s = 40 {last:.5}, steady {:.5}: {:+.3}% ({secs:.2} s, {} steps)",
        steady[0],
        100.0 * err,
        cl.len()
    );
    assert!(
        cl[0] > steady[0],
        "the first-step added-mass spike is positive"
    );
    assert!(err.abs() < 0.01, "{err}");
}

/// `heave-ar8`: last-period mean thrust coefficient within 3% of PteraSoftware 5.1.0 on the
/// same case, free wake 0.0080174 and prescribed 0.0080180 (criterion 9).
#[test]
fn heave_ar8_thrust_matches_pterasoftware() {
    for (overrides, reference, label) in [
        (&[][..], 0.0080174, "free"),
        (&["wake.rollup=false"][..], 0.0080180, "prescribed"),
    ] {
        let (_, ct, secs) = run("heave-ar8", overrides);
        let last = &ct[ct.len() - 25..];
        let mean = last.iter().sum::<f64>() / last.len() as f64;
        let err = mean / reference - 1.0;
        println!(
            "heave-ar8 {label} wake: mean C_T {mean:.6} against {reference}: {:+.2}% ({secs:.2} s)",
            100.0 * err
        );
        assert!(err.abs() < 0.03, "{label}: {mean} vs {reference}");
    }
}
