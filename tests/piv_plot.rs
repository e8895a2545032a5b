//! Comparison figure: SVG content, PNG pixels, bad paths.

use std::path::{Path, PathBuf};

use undulate::piv::plot::{ColorScale, Figure, Marker, Panel, write_png, write_svg};

/// Grid nodes per row and column.
const NX: usize = 41;
/// Grid rows.
const NY: usize = 31;
/// Vortex pair (x, y, Γ), the positive one upper left, the negative one lower right.
const PAIR: [(f64, f64, f64); 2] = [(0.16, 0.05, 0.02), (0.30, -0.05, -0.02)];
/// Lamb–Oseen core radius.
const RC: f64 = 0.025;
/// Uniform stream speed.
const U0: f64 = 0.02;

/// Velocity components and fields of one synthetic PIV-like snapshot.
struct Field {
    u: Vec<f64>,
    v: Vec<f64>,
    omega: Vec<f64>,
}

/// Lamb–Oseen vortices `(x, y, Γ)` in a uniform stream, sampled on the grid.
fn lamb_oseen(x: &[f64], y: &[f64], vortices: &[(f64, f64, f64)]) -> Field {
    let mut f = Field {
        u: vec![U0; NX * NY],
        v: vec![0.0; NX * NY],
        omega: vec![0.0; NX * NY],
    };
    for (iy, &yy) in y.iter().enumerate() {
        for (ix, &xx) in x.iter().enumerate() {
            let k = iy * NX + ix;
            for &(xc, yc, g) in vortices {
                let (dx, dy) = (xx - xc, yy - yc);
                let r2 = dx * dx + dy * dy;
                let e = (-r2 / (RC * RC)).exp();
                let ut = if r2 > 0.0 {
                    g / (2.0 * std::f64::consts::PI * r2) * (1.0 - e)
                } else {
                    0.0
                };
                f.u[k] -= ut * dy;
                f.v[k] += ut * dx;
                f.omega[k] += g / (std::f64::consts::PI * RC * RC) * e;
            }
        }
    }
    f
}

/// A quiver + vorticity panel of `f`.
fn vorticity_panel<'a>(title: &'a str, f: &'a Field, valid: &'a [bool]) -> Panel<'a> {
    Panel {
        title,
        u: &f.u,
        v: &f.v,
        scalar: &f.omega,
        scalar_label: "ω (1/s)",
        scale: ColorScale::Diverging,
        valid,
        arrows: true,
    }
}

/// Writes the three-panel figure into `dir` as compare.svg and compare.png; the count of
/// nodes that carry an arrow in each quiver panel.
fn write_fixture(dir: &Path) -> (PathBuf, PathBuf, usize) {
    let x: Vec<f64> = (0..NX).map(|i| i as f64 * 0.01).collect();
    let y: Vec<f64> = (0..NY).map(|j| -0.15 + j as f64 * 0.01).collect();
    let piv = lamb_oseen(&x, &y, &PAIR);
    let model_pair = [(0.17, 0.045, 0.018), (0.31, -0.055, -0.021)];
    let model = lamb_oseen(&x, &y, &model_pair);
    let body: Vec<(f64, f64)> = (0..=60)
        .map(|i| {
            let t = i as f64 / 60.0 * std::f64::consts::TAU;
            (0.02 + 0.05 * t.cos(), 0.015 * t.sin())
        })
        .collect();
    let valid: Vec<bool> = (0..NX * NY)
        .map(|k| {
            let (xx, yy) = (x[k % NX], y[k / NX]);
            let inside = ((xx - 0.02) / 0.06).powi(2) + (yy / 0.025).powi(2) <= 1.0;
            !inside && k % 97 != 5
        })
        .collect();
    let dq: Vec<f64> = (0..NX * NY)
        .map(|k| (piv.u[k] - model.u[k]).hypot(piv.v[k] - model.v[k]))
        .collect();
    let markers = |pair: &[(f64, f64, f64)]| -> Vec<Marker> {
        pair.iter()
            .map(|&(x, y, gamma)| Marker { x, y, gamma })
            .collect()
    };
    let fig = Figure {
        x: &x,
        y: &y,
        panels: vec![
            vorticity_panel("PIV", &piv, &valid),
            vorticity_panel("Model", &model, &valid),
            Panel {
                title: "|Δq| model − PIV",
                u: &piv.u,
                v: &piv.v,
                scalar: &dq,
                scalar_label: "|Δq| (m/s)",
                scale: ColorScale::Sequential,
                valid: &valid,
                arrows: false,
            },
        ],
        body: &body,
        markers: vec![markers(&PAIR), markers(&model_pair)],
        x_label: "x (m)",
        y_label: "y (m)",
        caption: "Lamb–Oseen pair, synthetic: RI = 0.97, NRMSE = 0.12",
    };
    let (svg, png) = (dir.join("compare.svg"), dir.join("compare.png"));
    write_svg(&fig, &svg).expect("svg");
    write_png(&fig, &png).expect("png");
    // 41 columns exceed 40 arrows per row: every second node, starting at index 1.
    let quiver_nodes = (0..NX * NY)
        .filter(|&k| valid[k] && k % NX % 2 == 1 && k / NX % 2 == 1)
        .count();
    (svg, png, quiver_nodes)
}

/// A fresh output directory under cargo's per-test temporary folder.
fn out_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn svg_has_titles_labels_and_arrows() {
    let (svg, _, quiver_nodes) = write_fixture(&out_dir("svg"));
    let text = std::fs::read_to_string(svg).unwrap();
    for s in [
        "PIV",
        "Model",
        "|Δq| model − PIV",
        "x (m)",
        "y (m)",
        "ω (1/s)",
    ] {
        assert!(text.contains(s), "missing {s}");
    }
    assert!(text.contains("RI = 0.97"));
    let lines = ["<line", "<polyline", "<path"]
        .iter()
        .map(|t| text.matches(t).count())
        .sum::<usize>();
    let arrows = 2 * quiver_nodes;
    assert!(
        (arrows..arrows + 60).contains(&lines),
        "{lines} line elements for {arrows} arrows"
    );
    assert!(text.matches("<circle").count() >= 8);
}

/// Mean pixel position and count of red-ish and blue-ish pixels in the left third (first panel).
fn red_blue_centroids(rgb: &[u8], w: usize, h: usize) -> [(f64, f64, usize); 2] {
    let mut acc = [(0.0, 0.0, 0usize); 2];
    for py in 0..h {
        for px in 0..w / 3 {
            let k = 3 * (py * w + px);
            let (r, g, b) = (rgb[k] as i32, rgb[k + 1] as i32, rgb[k + 2] as i32);
            let class = if r > 90 && r > g + 60 && r > b + 40 {
                0
            } else if b > 90 && b > r + 60 && b > g + 20 {
                1
            } else {
                continue;
            };
            acc[class].0 += px as f64;
            acc[class].1 += py as f64;
            acc[class].2 += 1;
        }
    }
    acc.map(|(x, y, n)| (x / n.max(1) as f64, y / n.max(1) as f64, n))
}

#[test]
fn png_decodes_with_red_core_upper_left_and_blue_lower_right() {
    let (_, png_path, _) = write_fixture(&out_dir("png"));
    let file = std::io::BufReader::new(std::fs::File::open(&png_path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let (w, h) = (info.width as usize, info.height as usize);
    assert!(w >= 800 && h >= 600, "{w}×{h}");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let rgb = &buf[..info.buffer_size()];
    assert!(rgb.chunks(3).any(|p| p != &rgb[..3]), "single colour");
    let [red, blue] = red_blue_centroids(rgb, w, h);
    assert!(red.2 > 300 && blue.2 > 300, "red {red:?} blue {blue:?}");
    // The colour bar adds red above blue at one x; the cores must still pull the centroids
    // well apart: red left of and above blue (pixel y grows downwards).
    assert!(
        blue.0 - red.0 > 100.0 && blue.1 - red.1 > 100.0,
        "red {red:?} blue {blue:?}"
    );
    let grey = rgb.chunks(3).filter(|p| p == &[200, 200, 200]).count();
    assert!(grey > 500, "{grey} invalid-grey pixels");
}

#[test]
fn missing_directory_is_an_error() {
    let dir = out_dir("bad");
    let fig = Figure {
        x: &[0.0, 1.0],
        y: &[0.0, 1.0],
        panels: vec![Panel {
            title: "t",
            u: &[0.0; 4],
            v: &[1.0; 4],
            scalar: &[0.0, 1.0, 2.0, 3.0],
            scalar_label: "s",
            scale: ColorScale::Sequential,
            valid: &[true; 4],
            arrows: true,
        }],
        body: &[],
        markers: vec![],
        x_label: "x",
        y_label: "y",
        caption: "",
    };
    let bad = dir.join("no-such-dir");
    assert!(write_svg(&fig, &bad.join("a.svg")).is_err());
    assert!(write_png(&fig, &bad.join("a.png")).is_err());
    write_png(&fig, &dir.join("ok.png")).expect("1×1-panel png");
    let short = Figure {
        x: &[0.0, 1.0, 2.0],
        ..fig
    };
    let err = write_svg(&short, &dir.join("short.svg")).unwrap_err();
    assert!(err.to_string().contains("grid has 6"), "{err}");
}
