//! Reader acceptance tests (spec piv.md 2.11, 7 A and B).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use undulate::piv::inspect::Inspection;
use undulate::piv::write::Writer;
use undulate::piv::{Format, LengthUnit, PivField, ReadOptions, SourceInfo, VelocityUnit, read};

/// The shared sample directory (`../shared/piv-samples` from the main repository).
const SAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/piv-samples");

fn sample(name: &str) -> PathBuf {
    Path::new(SAMPLES).join(name)
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/piv")
        .join(name)
}

fn scratch(name: &str, content: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("undulate-piv-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

fn rd(p: &Path) -> PivField {
    read(p, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn err(p: &Path, opts: &ReadOptions) -> String {
    read(p, opts).expect_err("expected an error").to_string()
}

/// Central-difference ω in file units (`to_file` multiplies the coordinates back): interior
/// nodes whose four neighbours are valid (spec piv.md 2.11).
fn vorticity(f: &PivField, to_file: f64) -> (usize, f64, f64) {
    let (mut n, mut lo, mut hi) = (0, f64::INFINITY, f64::NEG_INFINITY);
    let (x, y): (Vec<f64>, Vec<f64>) = (
        f.x.iter().map(|c| c * to_file).collect(),
        f.y.iter().map(|c| c * to_file).collect(),
    );
    for iy in 1..f.ny() - 1 {
        for ix in 1..f.nx() - 1 {
            let [e, w, nn, s] = [
                f.at(ix + 1, iy),
                f.at(ix - 1, iy),
                f.at(ix, iy + 1),
                f.at(ix, iy - 1),
            ];
            if [e, w, nn, s].iter().all(|&k| f.valid[k]) {
                let om = (f.v[e] - f.v[w]) / (x[ix + 1] - x[ix - 1])
                    - (f.u[nn] - f.u[s]) / (y[iy + 1] - y[iy - 1]);
                n += 1;
                lo = lo.min(om);
                hi = hi.max(om);
            }
        }
    }
    (n, lo, hi)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

struct Golden {
    file: &'static str,
    nx: usize,
    ny: usize,
    dx: f64,
    dy: f64,
    valid: usize,
    invalid: usize,
    omega: (usize, f64, f64),
}

const GOLDEN: [Golden; 8] = [
    Golden {
        file: "openpiv-exp1.txt",
        nx: 30,
        ny: 22,
        dx: 16.0,
        dy: 16.0,
        valid: 660,
        invalid: 0,
        omega: (560, -0.15534375, 0.197171875),
    },
    Golden {
        file: "insight-soapfilm.vec",
        nx: 63,
        ny: 63,
        dx: 0.31248,
        dy: 0.312479,
        valid: 3616,
        invalid: 353,
        omega: (3114, -0.1342725934459804, 0.1197596646185354),
    },
    Golden {
        file: "insight-soapfilm-run2.vec",
        nx: 63,
        ny: 63,
        dx: 0.31248,
        dy: 0.312479,
        valid: 3610,
        invalid: 359,
        omega: (3100, -0.1502816180235534, 0.12187499999999993),
    },
    Golden {
        file: "davis8-piv-challenge.txt",
        nx: 64,
        ny: 64,
        dx: 0.6211,
        dy: 0.62105,
        valid: 1566,
        invalid: 2530,
        omega: (1166, -8.450729037313266, 2.449966842736146),
    },
    Golden {
        file: "insight-day2-frame0.vec",
        nx: 41,
        ny: 43,
        dx: 32.0,
        dy: 32.0,
        valid: 1500,
        invalid: 263,
        omega: (1226, -0.1284936875, 0.144556765625),
    },
    Golden {
        file: "openpiv-6col-intertest.txt",
        nx: 40,
        ny: 32,
        dx: 1.88232,
        dy: 1.88232,
        valid: 565,
        invalid: 715,
        omega: (470, -35.22605714640111, 37.4220794221901),
    },
    Golden {
        file: "openpiv-pair0.txt",
        nx: 79,
        ny: 63,
        dx: 0.94122,
        dy: 0.94122,
        valid: 2511,
        invalid: 2466,
        omega: (2315, -14.965302869287978, 17.138150903294353),
    },
    Golden {
        file: "openpiv-strongvortex-caseB.txt",
        nx: 31,
        ny: 31,
        dx: 16.0,
        dy: 16.0,
        valid: 961,
        invalid: 0,
        omega: (841, -0.165446875, 0.49395221875),
    },
];

#[test]
fn table_2_11_every_row() {
    for g in &GOLDEN {
        let f = rd(&sample(g.file));
        let ins = Inspection::of(&f);
        let to_file = ins.x.step_file / ins.x.step;
        assert_eq!((f.nx(), f.ny()), (g.nx, g.ny), "{}", g.file);
        assert!(
            rel(ins.x.step_file, g.dx) < 1e-4 && rel(ins.y.step_file, g.dy) < 1e-4,
            "{}: {:?} {:?}",
            g.file,
            ins.x,
            ins.y
        );
        assert_eq!((ins.valid, ins.invalid), (g.valid, g.invalid), "{}", g.file);
        assert!(!f.source.y_flipped);
        assert!(f.x.windows(2).all(|w| w[1] > w[0]) && f.y.windows(2).all(|w| w[1] > w[0]));
        let (n, lo, hi) = vorticity(&f, to_file);
        eprintln!(
            "{}: {}x{} d=({}, {}) {}/{} omega {n} [{lo:e}, {hi:e}]",
            g.file,
            f.nx(),
            f.ny(),
            ins.x.step_file,
            ins.y.step_file,
            ins.valid,
            ins.invalid
        );
        assert_eq!(n, g.omega.0, "{}", g.file);
        assert!(
            rel(lo, g.omega.1) <= 1e-12 && rel(hi, g.omega.2) <= 1e-12,
            "{}: {lo:e} {hi:e}",
            g.file
        );
    }
    let inter = Inspection::of(&rd(&sample("openpiv-6col-intertest.txt")));
    assert_eq!(inter.nan, 712);
}

#[test]
fn a1_inspect_three_samples() {
    let exp1 = Inspection::of(&rd(&sample("openpiv-exp1.txt")));
    assert_eq!(
        (exp1.format.as_str(), exp1.length_unit, exp1.velocity_unit),
        ("openpiv", LengthUnit::Pixel, VelocityUnit::PixelPerFrame)
    );
    assert_eq!(exp1.extras["s2n"], [28.5008, 88.3049]);
    assert_eq!(exp1.y_vs_row, "increasing");

    let ins = Inspection::of(&rd(&sample("insight-soapfilm.vec")));
    assert_eq!(ins.format, "insight");
    assert_eq!(ins.flags, BTreeMap::from([(1, 3616), (-1, 276), (-3, 77)]));
    assert_eq!(ins.file_length_unit.as_deref(), Some("mm"));
    assert_eq!(
        (ins.length_unit, ins.velocity_unit),
        (LengthUnit::Metre, VelocityUnit::MetrePerSecond)
    );
    assert_eq!(ins.pulse_dt_s, Some(2000e-6));
    assert_eq!(ins.header["MicrometersPerPixelX"], "19.530001");
    assert_eq!(ins.header["OriginInImageY"], "0.000000");
    assert_eq!(ins.frame, Some(1));
    assert_eq!(ins.y_vs_row, "decreasing");

    let dav = Inspection::of(&rd(&sample("davis8-piv-challenge.txt")));
    assert_eq!(
        (dav.format.as_str(), dav.valid, dav.zeros),
        ("davis", 1566, 2530)
    );
    assert_eq!(
        (dav.length_unit, dav.velocity_unit),
        (LengthUnit::Metre, VelocityUnit::MetrePerSecond)
    );
    assert!(rel(dav.x.step_file, 0.6211) < 1e-4);
    let keep = read(
        &sample("davis8-piv-challenge.txt"),
        &ReadOptions {
            zero_is_invalid: Some(false),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(keep.valid.iter().filter(|&&v| v).count(), 4096);

    let day2 = Inspection::of(&rd(&sample("insight-day2-frame0.vec")));
    assert_eq!(day2.flags, BTreeMap::from([(1, 1500), (-1, 263)]));
    assert_eq!(
        day2.velocity_unit,
        VelocityUnit::PixelPerDeltaT { dt_s: 55000e-6 }
    );
    assert_eq!(day2.frame, Some(5000));
    let json = serde_json::to_string(&day2).unwrap();
    assert!(
        json.contains("\"valid\":1500") && json.contains("pixel-per-delta-t"),
        "{json}"
    );
    let text = day2.to_string();
    assert!(
        text.contains("41×43") && text.contains("1500 valid"),
        "{text}"
    );
}

#[test]
fn a3_regressions_against_pivpy() {
    // 6-column OpenPIV: mask = 0 keeps the vectors.
    let b = rd(&sample("openpiv-strongvortex-caseB.txt"));
    assert_eq!(b.valid.iter().filter(|&&v| v).count(), 961);
    assert!(b.u.iter().any(|&u| u != 0.0));
    // Insight and DaVis in SI: m and m/s.
    let ins = rd(&sample("insight-soapfilm.vec"));
    assert_eq!(ins.length, LengthUnit::Metre);
    assert!(rel(ins.x[0], 0.31248e-3) < 1e-15 && rel(ins.y[ins.ny() - 1], -0.31248e-3) < 1e-15);
    let dav = rd(&sample("davis8-piv-challenge.txt"));
    assert!(rel(dav.x[0], -14.9635e-3) < 1e-15);
    // px files need a calibration, named by flag.
    let mut exp1 = rd(&sample("openpiv-exp1.txt"));
    assert!(
        exp1.clone()
            .to_si(None, Some(0.1))
            .unwrap_err()
            .to_string()
            .contains("--px-size")
    );
    assert!(
        exp1.clone()
            .to_si(Some(1e-5), None)
            .unwrap_err()
            .to_string()
            .contains("--frame-dt")
    );
    let (x0, u0) = (exp1.x[3], exp1.u[7]);
    exp1.to_si(Some(2e-5), Some(0.5)).unwrap();
    assert_eq!((exp1.x[3], exp1.u[7]), (x0 * 2e-5, u0 * (2e-5 / 0.5)));
    let mut day2 = rd(&sample("insight-day2-frame0.vec"));
    let u0 = day2.u[100];
    day2.to_si(Some(1e-5), None).unwrap();
    assert_eq!(day2.u[100], u0 * (1e-5 / 0.055));
    // y-down flip of an OpenPIV file: applied once.
    let down = read(
        &sample("openpiv-exp1.txt"),
        &ReadOptions {
            y_down: Some(true),
            ..Default::default()
        },
    )
    .unwrap();
    let up = rd(&sample("openpiv-exp1.txt"));
    assert!(down.source.y_flipped && down.y[0] == -352.0 && down.y[21] == -16.0);
    let (k_up, k_down) = (up.at(4, 0), down.at(4, 21));
    assert_eq!((down.u[k_down], down.v[k_down]), (up.u[k_up], -up.v[k_up]));
}

#[test]
fn a4_robustness() {
    let o = ReadOptions::default();
    // CRLF, tabs, header, NaN, -0, interpolated flag, masked.
    let p = scratch(
        "crlf.txt",
        "# x\ty\tu\tv\tflags\tmask\r\n1\t1\t0.5\t-0\t0\t0\r\n2\t1\tNaN\tnan\t1\t0\r\n1\t2\t-0.25\t1e-1\t2\t0\r\n2\t2\t1\t1\t0\t1\r\n",
    );
    let f = rd(&p);
    assert_eq!(f.valid, vec![true, false, true, false]);
    assert_eq!(f.flag, vec![0, 1, 2, 10]);
    assert_eq!(f.v[0].to_bits(), (-0.0f64).to_bits());
    let no_interp = read(
        &p,
        &ReadOptions {
            keep_interpolated: false,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(no_interp.valid, vec![true, false, false, false]);
    // Comma separated, trailing blanks, blank lines, comments, y fastest → same field as x fastest.
    let xf = rd(&scratch("xf.txt", "1 1 1 2\n2 1 3 4\n1 2 5 6\n2 2 7 8\n"));
    let yf = rd(&scratch(
        "yf.txt",
        "# comment\n\n1, 1, 1, 2   \n1, 2, 5, 6\t\n\n2, 1, 3, 4\n2, 2, 7, 8\n",
    ));
    assert_eq!((xf.u.clone(), xf.v.clone()), (yf.u.clone(), yf.v.clone()));
    assert_eq!(xf.u, vec![1.0, 3.0, 5.0, 7.0]);
    // Decimal comma (DaVis).
    let d = rd(&scratch(
        "d.txt",
        "#DaVis 8.1.6 2D-vector 32 2 1 \"position\" \"mm\" \"position\" \"mm\" \"velocity\" \"m/s\"\n1,5\t2\t0\t-0\n2,5\t2\t-1,25\t3\n",
    ));
    assert_eq!(
        (d.valid.clone(), d.u[1], d.x[1]),
        (vec![false, true], -1.25, 2.5e-3)
    );
    // PIVlab header variants: 3 lines; titles only (tab); no titles (space) → px.
    let rows = "1,2,0.1,0.2,1\r\n1,3,0.1,NaN,0\r\n2,2,0.3,0.4,2\r\n2,3,0.5,0.6,1\r\n";
    let head3 = "PIVlab, ASCII chart output - 13-Dec-2026\r\nFRAME: 7, filenames: a & b, conversion factor xy (px -> m): 0.001, conversion factor uv (px/frame -> m/s): 0.01\r\nx [m],y [m],u [m/s],v [m/s],Vector type [-]\r\n";
    let p3 = rd(&scratch("pl3.txt", &format!("{head3}{rows}")));
    assert_eq!(
        (p3.source.format.as_str(), p3.length, p3.source.frame),
        ("pivlab", LengthUnit::Metre, Some(7))
    );
    assert!(p3.source.y_flipped && p3.y == vec![-3.0, -2.0]);
    assert_eq!(p3.valid, vec![false, true, true, true]);
    assert_eq!(p3.source.aux["calxy"], "0.001");
    let tab = rd(&scratch(
        "pl1.txt",
        &format!(
            "x [px]\ty [px]\tu [px/frame]\tv [px/frame]\tVector type [-]\n{}",
            rows.replace(',', "\t")
        ),
    ));
    assert_eq!(
        (tab.length, tab.velocity),
        (LengthUnit::Pixel, VelocityUnit::PixelPerFrame)
    );
    let head2: String = head3
        .lines()
        .take(2)
        .map(|l| format!("{l}\n"))
        .collect::<String>()
        .replace("0.001", "1");
    let sp = rd(&scratch(
        "pl2.txt",
        &format!("{head2}{}", rows.replace(',', " ")),
    ));
    assert_eq!(
        (sp.length, sp.u.clone()),
        (LengthUnit::Pixel, tab.u.clone())
    );
    // Missing row → grid error; bad token → line and token; VC7 → converter; unknown.
    let missing = scratch(
        "missing.txt",
        "0 0 1 1\n1 0 1 1\n2 0 1 1\n0 1 1 1\n1 1 1 1\n",
    );
    assert!(
        err(&missing, &o).ends_with("missing.txt: not a full rectilinear grid: 5 rows, nx=3, ny=2"),
        "{}",
        err(&missing, &o)
    );
    let bad = scratch("bad.txt", "0 0 1 1\n1 0 1 1\n0 1 abc 1\n");
    assert!(
        err(&bad, &o).ends_with("bad.txt:3: 'abc' is not a number"),
        "{}",
        err(&bad, &o)
    );
    let vc7 = err(&sample("davis-jet-B00001.VC7"), &o);
    assert!(
        vc7.contains("LaVision binary: convert with tools/piv_convert.py (pip install lvpyio)")
            && !vc7.contains('\n')
    );
    let cols = scratch("cols.txt", "1 2 3\n");
    assert!(err(&cols, &o).contains("cols.txt:1: expected 4-6 columns"));
    #[cfg(not(feature = "hdf5"))]
    assert!(err(&sample("pivlab-test.mat"), &o).contains("feature `hdf5`"));
    // Tecplot: several zones = frames, SOLUTIONTIME, columns by name (Vx, Vy, isNaN), BLOCK.
    let tp = "TITLE = \"t\"\nVARIABLES = \"X\" \"Y\"\n \"Vx\" \"Vy\" \"isNaN\"\nZONE T=\"a\", I=2, J=1, F=POINT, SOLUTIONTIME=0.5\n0 0 1 2 0\n1 0 3 4 1\nZONE T=\"b\" I=2 J=1 DATAPACKING=BLOCK SOLUTIONTIME=1.5\n0 1\n0 0\n5 6\n7 8\n0 0\n";
    let p = scratch("multi.dat", tp);
    let z0 = rd(&p);
    let z1 = read(
        &p,
        &ReadOptions {
            frame: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        (z0.time_s, z0.valid.clone(), z0.source.format.as_str()),
        (Some(0.5), vec![true, false], "tecplot")
    );
    assert_eq!(
        (z1.time_s, z1.u.clone(), z1.v.clone(), z1.source.frame),
        (Some(1.5), vec![5.0, 6.0], vec![7.0, 8.0], Some(1))
    );
    assert!(
        err(
            &p,
            &ReadOptions {
                frame: Some(2),
                ..Default::default()
            }
        )
        .contains("frame 2 not in the file (2 zones)")
    );
    // --format overrides detection.
    let forced = read(
        &scratch("f.txt", "0 0 1 1\n1 0 1 1\n"),
        &ReadOptions {
            format: Some(Format::Canonical),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        (forced.source.format.as_str(), forced.length),
        ("canonical", LengthUnit::Metre)
    );
}

#[test]
fn a5_mat_v5() {
    for (name, stage, du) in [
        ("pivlab-v5.mat", "smoothed", 1.0),
        ("pivlab-v5-raw.mat", "filtered", 0.5),
    ] {
        let f = read(
            &fixture(name),
            &ReadOptions {
                y_down: Some(false),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(f.source.format, "pivlab-mat");
        assert_eq!(f.source.aux["stage"], stage);
        assert_eq!(
            f.x,
            (0..10).map(|i| 4.0 + 3.0 * i as f64).collect::<Vec<_>>()
        );
        assert_eq!(
            f.y,
            (0..8).map(|i| 4.0 + 3.0 * i as f64).collect::<Vec<_>>()
        );
        assert_eq!(
            (f.length, f.velocity),
            (LengthUnit::Pixel, VelocityUnit::PixelPerFrame)
        );
        // MATLAB (row 2, col 3) is typevector 0; (row 5, col 7) is 2 (kept valid).
        let (k0, k2) = (f.at(3, 2), f.at(7, 5));
        assert!(!f.valid[k0] && f.valid[k2] && f.flag[k2] == 2);
        assert_eq!(f.valid.iter().filter(|&&v| v).count(), 79);
        let k = f.at(5, 4);
        assert!((f.u[k] - (0.01 * f.x[5] + 0.001 * f.y[4] + du)).abs() < 1e-15);
        let down = rd(&fixture(name));
        assert!(
            down.source.y_flipped && down.y[0] == -25.0 && down.v[down.at(5, 7 - 4)] == -f.v[k]
        );
    }
    let e = err(&fixture("pivlab-v5-cells.mat"), &ReadOptions::default());
    assert!(
        e.contains("cell arrays need MAT 7.3 or ASCII export") && !e.contains('\n'),
        "{e}"
    );
}

/// Lamb–Oseen vortex (Γ = 2, r_c = 0.1) in a uniform stream, 41×31, masked disk and NaNs (spec piv.md 7 B).
fn lamb_oseen() -> PivField {
    let (nx, ny) = (41, 31);
    let x: Vec<f64> = (0..nx).map(|i| (i as f64 - 20.0) * 0.05).collect();
    let y: Vec<f64> = (0..ny).map(|j| (j as f64 - 15.0) * 0.05).collect();
    let (gamma, rc, (xc, yc)) = (2.0, 0.1, (0.012, -0.021));
    let (mut u, mut v, mut valid) = (vec![], vec![], vec![]);
    for (k, (yy, xx)) in y
        .iter()
        .flat_map(|yy| x.iter().map(move |xx| (yy, xx)))
        .enumerate()
    {
        let (dx, dy) = (xx - xc, yy - yc);
        let r2 = dx * dx + dy * dy;
        let ut = gamma / (2.0 * std::f64::consts::PI * r2) * (1.0 - (-r2 / (rc * rc)).exp());
        let disk = (xx - 0.5).powi(2) + (yy - 0.25).powi(2) < 0.12f64.powi(2);
        let hole = k % 53 == 7;
        u.push(if hole { f64::NAN } else { 1.0 - ut * dy });
        v.push(if hole { f64::NAN } else { ut * dx });
        valid.push(!disk && !hole);
    }
    PivField {
        flag: valid.iter().map(|&b| i32::from(!b)).collect(),
        x,
        y,
        u,
        v,
        valid,
        length: LengthUnit::Metre,
        velocity: VelocityUnit::MetrePerSecond,
        time_s: Some(0.25),
        pulse_dt_s: None,
        extra: BTreeMap::new(),
        source: SourceInfo::default(),
    }
}

#[test]
fn b_round_trips() {
    let f = lamb_oseen();
    assert!(f.valid.iter().filter(|&&v| !v).count() > 40);
    let cases = [
        (Writer::OpenPiv5, "o5.txt", true, Some(true)),
        (Writer::OpenPiv6, "o6.txt", true, Some(true)),
        (Writer::Insight, "i.vec", false, None),
        (Writer::Davis, "d.txt", false, None),
        (Writer::Pivlab, "p.txt", true, None),
        (Writer::TecplotPoint, "tp.dat", true, Some(true)),
        (Writer::TecplotBlock, "tb.dat", true, Some(true)),
        (Writer::Canonical, "c.txt", true, None),
    ];
    for (w, name, y_down, opt) in cases {
        let text = w.write(&f, y_down);
        if w == Writer::Pivlab {
            assert_eq!(text.matches("\r\n").count(), 3 + 41 * 31);
            let data: Vec<&str> = text.lines().skip(3).take(2).collect();
            assert_eq!(
                data[0].split(',').next(),
                data[1].split(',').next(),
                "y fastest"
            );
            assert!(text.contains("NaN"));
        }
        let p = scratch(name, &text);
        let mut r = read(
            &p,
            &ReadOptions {
                y_down: opt,
                ..Default::default()
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.source.y_flipped, y_down, "{w:?}");
        assert_eq!(r.valid, f.valid, "{w:?} masks");
        let pixel = r.length == LengthUnit::Pixel;
        if pixel {
            // OpenPIV is px, px/frame: SI conversion is one exact multiplication.
            let (x0, u0) = (r.x.clone(), r.u.clone());
            r.to_si(Some(0.5), Some(0.25)).unwrap();
            assert!(r.x.iter().zip(&x0).all(|(a, b)| *a == b * 0.5));
            assert!(
                r.u.iter()
                    .zip(&u0)
                    .all(|(a, b)| a.to_bits() == (b * 2.0).to_bits())
            );
        }
        let (sx, sv) = if pixel { (0.5, 2.0) } else { (1.0, 1.0) };
        let lf = if w.writes_mm() { 1e3 } else { 1.0 };
        let p = w.precision();
        let close = |read: f64, truth: f64, file_scale: f64, si: f64| {
            let written = truth * file_scale;
            (read / si * file_scale - written).abs()
                <= p.half_ulp(written) * (1.0 + 1e-9) + 4.0 * f64::EPSILON * written.abs()
        };
        assert!(
            r.x.iter().zip(&f.x).all(|(a, b)| close(*a, *b, lf, sx)),
            "{w:?} x {:?}",
            r.x
        );
        assert!(
            r.y.iter().zip(&f.y).all(|(a, b)| close(*a, *b, lf, sx)),
            "{w:?} y {:?}",
            r.y
        );
        for k in (0..f.u.len()).filter(|&k| f.valid[k]) {
            assert!(
                close(r.u[k], f.u[k], 1.0, sv) && close(r.v[k], f.v[k], 1.0, sv),
                "{w:?} node {k}: {} {} vs {} {}",
                r.u[k],
                r.v[k],
                f.u[k],
                f.v[k]
            );
        }
        if w == Writer::Canonical {
            let bits = |c: &[f64]| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert!(
                bits(&r.u) == bits(&f.u) && bits(&r.v) == bits(&f.v),
                "canonical is exact"
            );
            assert_eq!(r.time_s, Some(0.25));
        }
    }
}

#[cfg(feature = "hdf5")]
#[test]
fn a3_a5_hdf5_files() {
    let up = ReadOptions {
        y_down: Some(false),
        ..Default::default()
    };
    let m = read(&sample("pivlab-test.mat"), &up).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        m.x,
        (0..10).map(|i| 4.0 + 3.0 * i as f64).collect::<Vec<_>>()
    );
    assert_eq!(
        m.y,
        (0..8).map(|i| 4.0 + 3.0 * i as f64).collect::<Vec<_>>()
    );
    let tv0 = m.flag.iter().filter(|&&c| c == 0).count();
    assert_eq!(m.valid.iter().filter(|&&v| !v).count(), tv0);
    eprintln!("pivlab-test.mat: {}", Inspection::of(&m));
    let nc = read(&sample("pivpy-intertest.nc"), &up).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((nc.nx(), nc.ny()), (40, 32));
    assert!(
        nc.u.iter().all(|&u| u == 0.0),
        "pivpy zeroed these velocities"
    );
    assert_eq!(
        nc.valid.iter().filter(|&&v| v).count(),
        565,
        "chc = interTest's flags"
    );
    eprintln!("pivpy-intertest.nc: {}", Inspection::of(&nc));
}

/// Spec 2.6, 7 A5: PIVlab's all-frames MAT 7.3 export ({3 x 1} cell arrays of object
/// references into `#refs#`, tests/data/piv/make_mat73_cells.py): each cell one frame, exact
/// against the generator's formulas; the empty smoothed stage passed over for the filtered
/// one; a frame past the last refused naming --piv-frame and the range.
#[cfg(feature = "hdf5")]
#[test]
fn a5_mat73_cell_arrays_are_frames() {
    let file = fixture("pivlab-v73-cells.mat");
    let opts = |k| ReadOptions {
        y_down: Some(false),
        frame: Some(k),
        ..Default::default()
    };
    for k in 0..3 {
        let m = read(&file, &opts(k)).unwrap_or_else(|e| panic!("frame {k}: {e}"));
        let f = k as f64;
        assert_eq!(m.x, [4.0, 7.0, 10.0, 13.0, 16.0], "frame {k}");
        assert_eq!(m.y, [4.0, 7.0, 10.0, 13.0], "frame {k}");
        assert_eq!(
            (m.source.frame, m.source.aux["frames"].as_str()),
            (Some(k as u64), "3")
        );
        for iy in 0..4 {
            for ix in 0..5 {
                let at = iy * 5 + ix;
                let (x, y) = (m.x[ix], m.y[iy]);
                let tv = if (iy, ix) == (k, k + 1) {
                    0
                } else if (iy, ix) == (3, k) {
                    2
                } else {
                    1
                };
                assert_eq!(
                    (m.flag[at], m.valid[at]),
                    (tv, tv != 0),
                    "frame {k} ({ix}, {iy})"
                );
                if tv != 0 {
                    assert_eq!(m.u[at], 0.01 * x + 0.001 * y + f + 0.5, "frame {k} u");
                    assert_eq!(m.v[at], -0.02 * x + 0.1 * f, "frame {k} v");
                }
            }
        }
    }
    let past = err(&file, &opts(3));
    assert!(
        past.contains("--piv-frame 3: the file holds 3 frames (0 to 2)"),
        "{past}"
    );
}
