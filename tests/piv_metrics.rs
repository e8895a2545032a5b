//! E1–E3: metric identities, PIV-vs-PIV goldens, frame dependence (spec piv.md 4.1, 7 E).

mod piv_samples;

use piv_samples::{analytic, insight, lamb_oseen, openpiv};
use std::f64::consts::PI;
use undulate::piv::grid::VectorField;
use undulate::piv::metrics::{Metrics, compare, local_indices};

fn map(f: &VectorField, g: impl Fn([f64; 2]) -> [f64; 2]) -> VectorField {
    let mut out = f.clone();
    for k in 0..f.grid.len() {
        [out.u[k], out.v[k]] = g(f.q(k));
    }
    out
}

fn reference() -> VectorField {
    let vortex = lamb_oseen(2.0, 0.1);
    analytic(0.05, 10, move |x, y| {
        let [u, v] = vortex(x - 0.013, y + 0.021);
        [u + 0.3, v - 0.1]
    })
}

#[test]
fn e1_identity_scaling_and_rotation() {
    let e = reference();
    let same = compare(&e, &e, None, Some(1.0)).unwrap();
    assert_eq!(same.n, 441);
    assert_eq!(same.rms, 0.0);
    assert_eq!((same.ri, same.msi, same.wri), (1.0, 1.0, 1.0));
    assert!(same.defined.contains(&"rms") && same.defined.contains(&"wmi"));

    let double = compare(&e, &map(&e, |[u, v]| [2.0 * u, 2.0 * v]), None, None).unwrap();
    assert!((double.ri - 1.0).abs() <= 1e-15);
    assert!((double.msi - 0.5).abs() <= 1e-15);
    assert!((double.nrmse - 1.0).abs() <= 1e-15);
    assert!(!double.defined.contains(&"e_over_u"));

    let turned = compare(&e, &map(&e, |[u, v]| [-v, u]), None, None).unwrap();
    assert!(turned.ri.abs() <= 1e-15, "{}", turned.ri);
    assert!((turned.msi - 1.0).abs() <= 1e-15);
    let local = local_indices(&e, &map(&e, |[u, v]| [-v, u]), None).unwrap();
    assert!(local.lsi.iter().all(|x| x.abs() <= 1e-15));
}

#[test]
fn e1_undefined_metrics_are_zero_and_listed_as_undefined() {
    let e = reference();
    let none = vec![false; e.grid.len()];
    let m = compare(&e, &e, Some(&none), Some(1.0)).unwrap();
    assert_eq!(m.n, 0);
    assert!(m.defined.is_empty(), "{:?}", m.defined);
    let json = serde_json::to_string(&m).unwrap();
    assert!(!json.contains("null") && !json.contains("NaN"));
}

struct Golden {
    n: usize,
    rms: f64,
    nrmse: f64,
    ri: f64,
    msi: f64,
    wri: f64,
    r_u: f64,
    r_v: f64,
}

fn check(name: &str, m: &Metrics, g: &Golden) {
    println!(
        "{name}: n={} rms={:?} nrmse={:?} ri={:?} msi={:?} wri={:?} r_u={:?} r_v={:?} (wmi={:?} r_omega={:?} n_omega={})",
        m.n, m.rms, m.nrmse, m.ri, m.msi, m.wri, m.r_u, m.r_v, m.wmi, m.r_omega, m.n_omega
    );
    assert_eq!(m.n, g.n, "{name}");
    for (what, got, want) in [
        ("rms", m.rms, g.rms),
        ("nrmse", m.nrmse, g.nrmse),
        ("ri", m.ri, g.ri),
        ("msi", m.msi, g.msi),
        ("wri", m.wri, g.wri),
        ("r_u", m.r_u, g.r_u),
        ("r_v", m.r_v, g.r_v),
    ] {
        assert!(
            (got - want).abs() <= 1e-12,
            "{name} {what}: {got} vs {want}"
        );
    }
}

#[test]
fn e2_piv_vs_piv_goldens() {
    let pairs = [
        (
            "insight soapfilm",
            insight("insight-soapfilm.vec"),
            insight("insight-soapfilm-run2.vec"),
            Golden {
                n: 3484,
                rms: 0.005182717384976467,
                nrmse: 0.1131912662324978,
                ri: 0.9938093901833889,
                msi: 0.9847615397185798,
                wri: 0.9954117738589735,
                r_u: 0.9954997764557587,
                r_v: 0.9920673073963986,
            },
        ),
        (
            "insight day2",
            insight("insight-day2-frame0.vec"),
            insight("insight-day2-frame1.vec"),
            Golden {
                n: 1461,
                rms: 0.5086463138142927,
                nrmse: 0.22237652412316253,
                ri: 0.9753736649980614,
                msi: 0.9962659606639968,
                wri: 0.979212123324152,
                r_u: 0.9702679344335846,
                r_v: 0.9778924288649073,
            },
        ),
        (
            "openpiv pair",
            openpiv("openpiv-pair0.txt"),
            openpiv("openpiv-pair1.txt"),
            Golden {
                n: 2511,
                rms: 7.443911176611647,
                nrmse: 1.1335752487968334,
                ri: 0.34743796280348244,
                msi: 0.9843884967398603,
                wri: 0.3607855691981092,
                r_u: 0.1382362220727385,
                r_v: 0.22328090485550853,
            },
        ),
    ];
    for (name, e, s, golden) in &pairs {
        check(name, &compare(e, s, None, None).unwrap(), golden);
    }
}

#[test]
fn e3_frame_dependence_of_ri() {
    let (u0, turn) = (1.0, 30f64.to_radians());
    let shape = |x: f64, y: f64| {
        [
            (2.0 * PI * x).sin() * (2.0 * PI * y).cos(),
            -(2.0 * PI * x).cos() * (2.0 * PI * y).sin(),
        ]
    };
    let raw = analytic(1.0 / 16.0, 8, shape);
    let mut disturbance = raw.clone();
    // Periodic grid: drop the last row and column so the mean is zero, then scale to rms 0.1 U.
    let keep: Vec<bool> = (0..raw.grid.len())
        .map(|k| raw.grid.node(k).0 < 16 && raw.grid.node(k).1 < 16)
        .collect();
    let ms = (0..raw.grid.len())
        .filter(|&k| keep[k])
        .map(|k| raw.u[k].powi(2) + raw.v[k].powi(2))
        .sum::<f64>()
        / 256.0;
    let scale = 0.1 * u0 / ms.sqrt();
    disturbance
        .u
        .iter_mut()
        .chain(disturbance.v.iter_mut())
        .for_each(|c| *c *= scale);
    let rotated = map(&disturbance, |[u, v]| {
        [
            u * turn.cos() - v * turn.sin(),
            u * turn.sin() + v * turn.cos(),
        ]
    });

    let lab = compare(&disturbance, &rotated, Some(&keep), None).unwrap();
    println!("lab-frame RI {:.16}", lab.ri);
    assert!((lab.ri - 0.8660254037844387).abs() <= 1e-15);

    let flume = |f: &VectorField| map(f, |[u, v]| [u + u0, v]);
    let with_stream = compare(&flume(&disturbance), &flume(&rotated), Some(&keep), None).unwrap();
    println!("flume-frame RI {:.16}", with_stream.ri);
    assert!(with_stream.ri >= 0.99 && with_stream.ri < 1.0);
}
