//! D2 (Γ1/Γ2 of solid-body rotation), D3 (PIV Challenge Case B goldens), D4 (clusters), matching, wake (spec piv.md 4.3, 4.4, 7 D).

mod piv_samples;

use piv_samples::{analytic, node_at, openpiv};
use std::f64::consts::{FRAC_2_PI, FRAC_PI_4};
use undulate::piv::derivatives::{NodeRect, contour_circulation, vorticity};
use undulate::piv::vortices::{
    Centre, GAMMA1_MIN, Neighbourhood, cluster, gamma1, gamma2, identify, jet_angle,
    lateral_spacing, longitudinal_spacing, match_vortices,
};

const CASE_B: &str = "openpiv-strongvortex-caseB.txt";

#[test]
fn d2_solid_body_rotation_gamma1_centre_and_gamma2_everywhere() {
    let f = analytic(0.25, 6, |x, y| [-2.0 * y, 2.0 * x]);
    for nb in [
        Neighbourhood::Disc { r: 2 },
        Neighbourhood::Square { r: 1 },
        Neighbourhood::Disc { r: 3 },
    ] {
        let g1 = gamma1(&f, nb);
        let centre = f.grid.at(6, 6);
        assert!(
            (g1.values[centre] - 1.0).abs() <= 1e-15,
            "{nb:?}: {}",
            g1.values[centre]
        );
        let g2 = gamma2(&f, nb);
        let interior: Vec<f64> = (0..f.grid.len())
            .filter(|&k| g2.valid[k])
            .map(|k| g2.values[k])
            .collect();
        let r = match nb {
            Neighbourhood::Disc { r } | Neighbourhood::Square { r } => r,
        };
        assert_eq!(interior.len(), (13 - 2 * r).pow(2));
        assert!(interior.iter().all(|v| (v - 1.0).abs() <= 1e-15), "{nb:?}");
    }
}

#[test]
fn d3_case_b_contour_circulations() {
    let f = openpiv(CASE_B);
    let (ix, iy) = f.grid.node(node_at(&f, 192.0, 272.0));
    for (r, printed) in [
        (2, 789.5877),
        (4, 1700.8464),
        (6, 1940.1480),
        (8, 1940.0968),
        (10, 1930.5275),
    ] {
        let gamma = contour_circulation(&f, NodeRect::around(&f.grid, ix, iy, r).unwrap()).unwrap();
        println!("half-width {r}: {gamma:.10}");
        assert!((gamma - printed).abs() <= 5e-5, "{gamma} vs {printed}");
    }
}

#[test]
fn d3_case_b_gamma1_gamma2_and_vorticity() {
    let f = openpiv(CASE_B);
    let cases = [
        (
            Neighbourhood::Disc { r: 1 },
            0.673790,
            (208.0, 288.0),
            Some(12),
        ),
        (
            Neighbourhood::Disc { r: 2 },
            0.673671,
            (192.0, 288.0),
            Some(12),
        ),
        (
            Neighbourhood::Disc { r: 3 },
            0.722027,
            (192.0, 272.0),
            Some(29),
        ),
        (
            Neighbourhood::Square { r: 2 },
            0.686835,
            (192.0, 272.0),
            None,
        ),
    ];
    for (nb, printed, at, cells) in cases {
        let (k, max) = gamma1(&f, nb).argmax().unwrap();
        let g2 = gamma2(&f, nb);
        let core = (0..f.grid.len())
            .filter(|&m| g2.valid[m] && g2.values[m] > FRAC_2_PI)
            .count();
        println!(
            "{nb:?}: Γ1 max {max:.9} at {:?}, Γ2 > 2/π cells {core}",
            f.grid.position(k)
        );
        assert!((max - printed).abs() <= 5e-7, "{nb:?}: {max}");
        assert_eq!(f.grid.position(k), at);
        if let Some(cells) = cells {
            assert_eq!(core, cells, "{nb:?}");
        }
    }
    let (k, max) = vorticity(&f).argmax().unwrap();
    println!("ω max {max:.14} at {:?}", f.grid.position(k));
    assert!((max - 0.49395221875).abs() <= 1e-9);
    assert_eq!(f.grid.position(k), (192.0, 240.0));
}

#[test]
fn d3_case_b_vortex_record() {
    let f = openpiv(CASE_B);
    let found = identify(&f, Neighbourhood::Disc { r: 2 }, GAMMA1_MIN);
    println!("{found:#?}");
    assert_eq!(found.len(), 1);
    let v = &found[0];
    assert!(v.centre.gamma > 0.0 && v.peak_omega > 0.0);
    assert!((v.centre.x - 192.0).abs() < 32.0 && (v.centre.y - 272.0).abs() < 32.0);
    assert!((v.core_radius - (v.area / std::f64::consts::PI).sqrt()).abs() < 1e-12);
}

#[test]
fn d4_two_close_point_vortices_cluster_to_one() {
    let a = Centre {
        x: 0.3,
        y: -0.2,
        gamma: 0.7,
    };
    let b = Centre {
        x: 0.3 + 6e-4,
        y: -0.2 + 8e-4,
        gamma: 0.25,
    };
    let far = Centre {
        x: 1.0,
        y: 0.0,
        gamma: 0.5,
    };
    let opposite = Centre {
        x: 0.3,
        y: -0.2005,
        gamma: -0.1,
    };
    let c = cluster(&[a, b, far, opposite], 2e-3);
    assert_eq!(c.len(), 3);
    let one = &c[0];
    assert_eq!(one.members, vec![0, 1]);
    assert_eq!(one.centre.gamma, a.gamma + b.gamma);
    assert_eq!(
        one.centre.x,
        (a.gamma * a.x + b.gamma * b.x) / (a.gamma + b.gamma)
    );
    assert_eq!(
        one.centre.y,
        (a.gamma * a.y + b.gamma * b.y) / (a.gamma + b.gamma)
    );
    let rg = (a.gamma * b.gamma).sqrt() / (a.gamma + b.gamma) * 1e-3;
    assert!((one.radius_gyration - rg).abs() < 1e-15);
    assert_eq!(cluster(&[a, b], 5e-4).len(), 2);
}

#[test]
fn matching_is_greedy_nearest_same_sign() {
    let e = [
        Centre {
            x: 0.0,
            y: 0.0,
            gamma: 1.0,
        },
        Centre {
            x: 1.0,
            y: 0.0,
            gamma: -1.0,
        },
        Centre {
            x: 5.0,
            y: 0.0,
            gamma: 1.0,
        },
    ];
    let s = [
        Centre {
            x: 0.95,
            y: 0.0,
            gamma: -0.5,
        },
        Centre {
            x: 0.05,
            y: 0.0,
            gamma: 2.0,
        },
        Centre {
            x: 0.02,
            y: 0.0,
            gamma: -3.0,
        },
    ];
    let m = match_vortices(&e, &s, 0.1);
    assert_eq!(m.pairs.len(), 2);
    assert_eq!((m.pairs[0].measured, m.pairs[0].simulated), (0, 1));
    assert_eq!((m.pairs[1].measured, m.pairs[1].simulated), (1, 0));
    assert_eq!(m.pairs[1].gamma_ratio, 0.5);
    assert_eq!((m.unmatched_measured, m.unmatched_simulated), (1, 1));
}

#[test]
fn wake_spacings_and_jet_angle() {
    let street: Vec<Centre> = (0..4)
        .map(|i| Centre {
            x: i as f64 * 0.5,
            y: if i % 2 == 0 { 0.1 } else { -0.1 },
            gamma: if i % 2 == 0 { 1.0 } else { -1.0 },
        })
        .collect();
    assert_eq!(longitudinal_spacing(&street, [1.0, 0.0]), Some(1.0));
    assert!((lateral_spacing(&street, [1.0, 0.0]).unwrap() - 0.2).abs() < 1e-15);
    let theta = jet_angle(&street[0], &street[1], [1.0, 0.0], |_, _| Some([1.0, 1.0])).unwrap();
    assert!((theta - FRAC_PI_4).abs() < 1e-15);
    assert_eq!(
        jet_angle(&street[0], &street[2], [1.0, 0.0], |_, _| Some([1.0, 0.0])),
        None
    );
}
