//! The normalized median test (Westerweel & Scarano 2005; spec piv.md 6, `--median-test`).

mod piv_samples;

use piv_samples::{analytic, lamb_oseen};
use undulate::piv::median::{MedianTest, outliers};

/// Outliers planted in a smooth field (a uniform stream through a Lamb-Oseen vortex whose
/// core spans several nodes) are all caught, and no clean vector is flagged, on the edges
/// (tested with the window moved inward) neither; dropouts next to them change nothing.
#[test]
fn planted_outliers_are_caught_and_nothing_else() {
    let vortex = lamb_oseen(2.0, 0.3);
    let mut f = analytic(0.05, 20, |x, y| {
        let [u, v] = vortex(x, y);
        [1.0 + u, v]
    });
    let (nx, ny) = (f.grid.nx(), f.grid.ny());
    // Isolated outliers: spikes, a sign flip, a zero vector, one in the vortex core.
    let planted = [
        (2, 2, [5.0, 0.0]),
        (nx - 3, 2, [1.0, 3.0]),
        (2, ny - 3, [0.0, 0.0]),
        (20, 20, [-1.0, 2.0]),
        (21, 17, [3.0, -3.0]),
        (5, 30, [-1.0, 0.0]),
        (33, 7, [1.5, 1.5]),
        (38, 12, [2.5, 0.2]),
        (12, 38, [0.2, -1.2]),
        (27, 26, [-2.0, -0.5]),
    ];
    for &(ix, iy, [u, v]) in &planted {
        let k = f.grid.at(ix, iy);
        (f.u[k], f.v[k]) = (u, v);
    }
    f.valid[f.grid.at(10, 10)] = false;
    f.valid[f.grid.at(6, 30)] = false;
    let test = MedianTest::default();
    // The eps of a field with a 1 px = 0.01 m/s calibration.
    let bad = outliers(&f, test.eps_px * 0.01, test.threshold);
    let flagged: Vec<(usize, usize)> = (0..bad.len())
        .filter(|&k| bad[k])
        .map(|k| f.grid.node(k))
        .collect();
    let mut want: Vec<(usize, usize)> = planted.iter().map(|&(x, y, _)| (x, y)).collect();
    want.sort_by_key(|&(x, y)| (y, x));
    assert_eq!(flagged, want);
    assert!(!bad[f.grid.at(10, 10)], "an invalid vector is not tested");
}

#[test]
fn parameters_parse_with_their_ranges() {
    assert_eq!("0.1,2".parse::<MedianTest>(), Ok(MedianTest::default()));
    assert_eq!(
        "0.2".parse::<MedianTest>().map(|t| (t.eps_px, t.threshold)),
        Ok((0.2, 2.0))
    );
    for bad in ["-1,2", "0.1,0", "x", "0.1,2,3", "nan"] {
        let e = bad.parse::<MedianTest>().unwrap_err();
        assert!(
            e.starts_with("--median-test") && e.contains("THRESH > 0"),
            "{e}"
        );
    }
}
