//! Figures drawn by the tool: `undulate plot RECORDING` (one figure per quantity the recording
//! has, PNG and SVG) and `undulate validate --plots DIR --json`.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{undulate, undulate_ok};

/// The files `plot` or `validate` says it wrote: path -> stated (width, height).
fn written(text: &str) -> BTreeMap<String, (u32, u32)> {
    text.lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("wrote ")?;
            let (path, size) = rest.rsplit_once(" (")?;
            let (w, h) = size.strip_suffix(')')?.split_once('x')?;
            Some((path.to_string(), (w.parse().ok()?, h.parse().ok()?)))
        })
        .collect()
}

/// Decodes a PNG: its width and height, and how many distinct colours it has.
fn decode_png(path: &Path) -> ((u32, u32), usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let pixels = &buf[..info.buffer_size()];
    let colours: std::collections::BTreeSet<&[u8]> = pixels.chunks(3).collect();
    ((info.width, info.height), colours.len())
}

/// Every stated figure exists as a PNG that decodes to its stated size with more than a
/// handful of colours (axes, text and data drawn, not a blank canvas), and as a non-empty SVG
/// document.
fn check_figures(files: &BTreeMap<String, (u32, u32)>, dir: &Path, stems: &[&str]) {
    let mut expected: Vec<String> = stems
        .iter()
        .flat_map(|s| ["png", "svg"].map(|e| dir.join(format!("{s}.{e}")).display().to_string()))
        .collect();
    expected.sort();
    assert_eq!(files.keys().cloned().collect::<Vec<_>>(), expected);
    for (path, &size) in files {
        let path = Path::new(path);
        if path.extension().unwrap() == "png" {
            let (decoded, colours) = decode_png(path);
            assert_eq!(decoded, size, "{}", path.display());
            assert!(colours > 20, "{}: {colours} colours", path.display());
        } else {
            let svg = std::fs::read_to_string(path).unwrap();
            assert!(svg.starts_with("<svg"), "{}", path.display());
            assert!(svg.trim_end().ends_with("</svg>"), "{}", path.display());
            let dims = format!("width=\"{}\" height=\"{}\"", size.0, size.1);
            assert!(svg.contains(&dims), "{}: no {dims}", path.display());
            assert!(svg.matches("<text").count() > 10, "{}", path.display());
        }
    }
}

/// A recording with every topic (the eel with its beam and boundary layer, recoil switched on
/// early) gives all six figures; a plate (no beam, no layer, recoil off) only three.
#[test]
fn plot_draws_what_the_recording_has() {
    let dir = tempfile::tempdir().unwrap();
    let eel = dir.path().join("eel.mcap");
    undulate_ok(&[
        "run",
        "eel-beam",
        "--set",
        "time.periods=1.2",
        "--set",
        "recoil.t_r_over_T=0.5",
        "--out",
        eel.to_str().unwrap(),
    ]);
    let out = dir.path().join("eel-figures");
    let o = undulate_ok(&[
        "plot",
        eel.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let files = written(&String::from_utf8_lossy(&o.stdout));
    let all = ["coefficients", "dp", "friction", "moment", "recoil", "wake"];
    check_figures(&files, &out, &all);

    let plate = dir.path().join("wagner.mcap");
    undulate_ok(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=0.5",
        "--out",
        plate.to_str().unwrap(),
    ]);
    let out = dir.path().join("plate-figures");
    let o = undulate_ok(&[
        "plot",
        plate.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--step",
        "10",
    ]);
    let files = written(&String::from_utf8_lossy(&o.stdout));
    check_figures(&files, &out, &["coefficients", "dp", "wake"]);

    // A step the recording does not have is the user's mistake: one line, exit 2.
    let o = undulate(&[
        "plot",
        plate.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--step",
        "26",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--step 26") && err.contains("1..=25"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// `--format svg` writes SVG only; a file that is not a recording is refused with exit 2.
#[test]
fn plot_format_and_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("w.mcap");
    let o = undulate(&[
        "run",
        "wagner",
        "--set",
        "time.t_end=0.2",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let out = dir.path().join("svg");
    let o = undulate_ok(&[
        "plot",
        rec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "svg",
    ]);
    let files = written(&String::from_utf8_lossy(&o.stdout));
    assert!(
        !files.is_empty() && files.keys().all(|p| p.ends_with(".svg")),
        "{files:?}"
    );
    let o = undulate(&["plot", "Cargo.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("give a recording (.mcap)"));
}

/// `validate --json` lists every anchor of the chosen groups with reference, computed,
/// error, tolerance and passed, consistently with the text table; `--plots` draws them.
#[test]
fn validate_json_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let groups = "Theodorsen,steady plate";
    let o = undulate_ok(&[
        "validate",
        "--group",
        groups,
        "--json",
        "--plots",
        dir.path().to_str().unwrap(),
    ]);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let text = undulate(&["validate", "--group", groups]);
    let table = String::from_utf8_lossy(&text.stdout);
    // The text table: a header line, then one line per anchor.
    let rows: Vec<&str> = table.lines().skip(1).collect();
    let anchors = report["anchors"].as_array().unwrap();
    assert_eq!(anchors.len(), rows.len());
    assert!(anchors.len() >= 5, "{}", anchors.len());
    for (a, row) in anchors.iter().zip(&rows) {
        let name = a["name"].as_str().unwrap();
        assert!(row.starts_with(name), "{row} / {name}");
        for field in ["reference", "computed", "error", "tolerance"] {
            assert!(a[field].is_f64(), "{name}: {field} = {}", a[field]);
        }
        let passed = a["error"].as_f64() <= a["tolerance"].as_f64();
        assert_eq!(a["passed"].as_bool(), Some(passed), "{name}");
        assert_eq!(row.ends_with("yes"), passed, "{row}");
    }
    let all = anchors.iter().all(|a| a["passed"] == true);
    assert_eq!(report["passed"].as_bool(), Some(all));
    let files = written(&String::from_utf8_lossy(&o.stderr));
    check_figures(&files, dir.path(), &["anchors"]);
    // An unknown group: exit 2, naming the flag and the groups there are.
    let o = undulate(&["validate", "--group", "Theodorsn"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--group Theodorsn") && err.contains("Wagner"),
        "{err}"
    );
}
