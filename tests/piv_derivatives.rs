//! D1, D2: grid-bias identity, contour circulation order, gradient criteria (spec piv.md 4.2, 4.3, 7 D).

mod piv_samples;

use piv_samples::{analytic, lamb_oseen};
use std::f64::consts::PI;
use undulate::piv::derivatives::{
    NodeRect, circulation_vorticity, contour_circulation, gradient, lambda_ci, lambda2,
    okubo_weiss, q_criterion, vorticity,
};

const GAMMA: f64 = 2.0;
const RC: f64 = 0.1;

#[test]
fn d1_lamb_oseen_vorticity_at_centre_matches_grid_bias_identity() {
    let golden = [
        (0.5, 56.3279180515878),
        (0.2, 62.405545803133),
        (0.1, 63.3447257362426),
    ];
    for (ratio, printed) in golden {
        let h = ratio * RC;
        let f = analytic(h, 3, lamb_oseen(GAMMA, RC));
        let w = vorticity(&f);
        let centre = f.grid.at(3, 3);
        let identity = GAMMA / (PI * h * h) * (1.0 - (-(h * h) / (RC * RC)).exp());
        println!(
            "h/rc={ratio}: omega_h(0)={:.15} identity={identity:.15}",
            w.values[centre]
        );
        assert!(w.valid[centre]);
        assert!((w.values[centre] - identity).abs() <= 1e-12);
        assert!((w.values[centre] - printed).abs() <= 1e-12);
    }
}

#[test]
fn d1_contour_circulation_error_is_second_order() {
    let golden = [(0.05, -1.06e-3), (0.02, -1.70e-4), (0.01, -4.24e-5)];
    let mut errors = Vec::new();
    for (h, printed) in golden {
        let m = (5.0 * RC / h).round() as usize;
        let f = analytic(h, m, lamb_oseen(GAMMA, RC));
        let rect = NodeRect::around(&f.grid, m, m, m).unwrap();
        let err = contour_circulation(&f, rect).unwrap() - GAMMA;
        println!("h={h}: contour error {err:.6e} (printed {printed:e})");
        assert!(
            (err - printed).abs() <= 0.005 * printed.abs(),
            "{err} vs {printed}"
        );
        errors.push(err);
    }
    let order = (errors[0] / errors[2]).ln() / 5f64.ln();
    println!("observed order {order:.4}");
    assert!((order - 2.0).abs() < 0.05);
}

#[test]
fn circulation_method_vorticity_of_solid_body_rotation_is_exact() {
    let f = analytic(0.25, 4, |x, y| [-1.5 * y, 1.5 * x]);
    let w = circulation_vorticity(&f, 1);
    let inner = (0..f.grid.len()).filter(|&k| w.valid[k]).count();
    assert_eq!(inner, 7 * 7);
    assert!(
        w.values
            .iter()
            .zip(&w.valid)
            .filter(|(_, ok)| **ok)
            .all(|(v, _)| (v - 3.0).abs() < 1e-14)
    );
}

/// Divergence-free linear fields u = a x + b y, v = c x − a y: one rotation-, one strain-dominated.
#[test]
fn d2_criteria_identities_on_divergence_free_linear_fields() {
    for (a, b, c) in [(0.3, -1.7, 1.1), (0.9, 0.4, 0.6)] {
        let f = analytic(0.1, 5, |x, y| [a * x + b * y, c * x - a * y]);
        let g = gradient(&f);
        let q_exact = -(a * a) - b * c;
        let mut checked = 0;
        for (t, _) in g.a.iter().zip(&g.valid).filter(|(_, ok)| **ok) {
            let q = q_criterion(t);
            let det = t[0][0] * t[1][1] - t[0][1] * t[1][0];
            assert!((q - q_exact).abs() <= 1e-14, "{q} vs {q_exact}");
            assert!((q - det).abs() <= 1e-14);
            assert!((lambda_ci(t) - q.max(0.0).sqrt()).abs() <= 1e-14);
            assert!((lambda2(t) + q).abs() <= 1e-14);
            assert!((okubo_weiss(t) + 4.0 * q).abs() <= 1e-14);
            checked += 1;
        }
        assert_eq!(checked, 9 * 9);
        println!("a={a} b={b} c={c}: Q={q_exact}");
    }
}
