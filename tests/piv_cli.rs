//! `undulate piv inspect` and `piv convert` from the command line (spec piv.md 6, 7 A1, A4).

mod common;

use common::undulate;

const SAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/piv-samples");

fn sample(name: &str) -> String {
    format!("{SAMPLES}/{name}")
}

/// Spec 7 A1 through the CLI: grid, spacing, units, valid counts, flag histograms, zeros.
#[test]
fn inspect_reports_the_samples() {
    let o = undulate(&[
        "piv",
        "inspect",
        "--json",
        &sample("openpiv-exp1.txt"),
        &sample("insight-soapfilm.vec"),
        &sample("davis8-piv-challenge.txt"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let reports: Vec<serde_json::Value> = serde_json::Deserializer::from_str(&text)
        .into_iter()
        .map(Result::unwrap)
        .collect();
    let [exp1, soap, davis] = &reports[..] else {
        panic!("three reports: {text}")
    };
    assert_eq!(
        (exp1["x"]["n"].as_u64(), exp1["y"]["n"].as_u64()),
        (Some(30), Some(22))
    );
    assert_eq!(exp1["x"]["step"], 16.0);
    assert_eq!(exp1["valid"], 660);
    assert_eq!(exp1["extras"]["s2n"], serde_json::json!([28.5008, 88.3049]));
    assert_eq!(
        (soap["x"]["n"].as_u64(), soap["valid"].as_u64()),
        (Some(63), Some(3616))
    );
    assert!((soap["x"]["step_file"].as_f64().unwrap() - 0.31248).abs() < 1e-6);
    assert_eq!(
        soap["flags"],
        serde_json::json!({"-3": 77, "-1": 276, "1": 3616})
    );
    assert_eq!(soap["pulse_dt_s"], 0.002);
    assert_eq!(
        (
            davis["x"]["n"].as_u64(),
            davis["valid"].as_u64(),
            davis["zeros"].as_u64()
        ),
        (Some(64), Some(1566), Some(2530))
    );
    assert!((davis["x"]["step_file"].as_f64().unwrap() - 0.6211).abs() < 1e-4);
}

/// Unreadable input: one line naming the file (and line), exit 2.
#[test]
fn bad_files_exit_2_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let ragged = dir.path().join("ragged.txt");
    std::fs::write(&ragged, "0 0 1 1\n1 0 1 1\n0 1 1 1\n1 1 1 1\n2 0 1 1\n").unwrap();
    let token = dir.path().join("token.txt");
    std::fs::write(&token, "0 0 1 1\n1 0 x 1\n").unwrap();
    for (file, says) in [
        (sample("davis-jet-B00001.VC7"), "tools/piv_convert.py"),
        (ragged.display().to_string(), "not a full rectilinear grid"),
        (token.display().to_string(), "token.txt:2"),
        (
            dir.path().join("missing.txt").display().to_string(),
            "missing.txt",
        ),
    ] {
        let o = undulate(&["piv", "inspect", &file]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{file}: {err}");
        assert!(
            err.contains(says) && err.trim().lines().count() == 1,
            "{file}: {err}"
        );
    }
    let o = undulate(&[
        "piv",
        "inspect",
        "--format",
        "nonsense",
        &sample("openpiv-exp1.txt"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--format nonsense"));
}

/// convert writes the canonical format, which reads back to the same inspection, and refuses
/// to overwrite its input.
#[test]
fn convert_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("soap.txt");
    let o = undulate(&[
        "piv",
        "convert",
        &sample("insight-soapfilm.vec"),
        "--to",
        "canonical",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let inspect = |f: &str| -> serde_json::Value {
        serde_json::from_slice(&undulate(&["piv", "inspect", "--json", f]).stdout).unwrap()
    };
    let (a, b) = (
        inspect(&sample("insight-soapfilm.vec")),
        inspect(out.to_str().unwrap()),
    );
    for key in ["valid", "invalid", "x", "y"] {
        assert_eq!(a[key]["n"], b[key]["n"], "{key}");
        assert_eq!(
            a.get(key).map(|v| v.is_number()),
            b.get(key).map(|v| v.is_number())
        );
    }
    assert_eq!(a["valid"], b["valid"]);
    let src = dir.path().join("src.txt");
    std::fs::copy(sample("openpiv-exp1.txt"), &src).unwrap();
    let o = undulate(&[
        "piv",
        "convert",
        src.to_str().unwrap(),
        "--to",
        "openpiv",
        "--out",
        src.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

/// Spec 2.6: `piv inspect` reports a MAT 7.3 cell array's frame and frame count;
/// `--piv-frame` past the last is exit 2 on one line naming the flag and the range.
#[cfg(feature = "hdf5")]
#[test]
fn mat73_cell_frames_from_the_command_line() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/piv/pivlab-v73-cells.mat"
    );
    let o = undulate(&["piv", "inspect", "--json", "--piv-frame", "2", file]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = report.as_array().map_or(&report, |a| &a[0]);
    assert_eq!(
        (r["frame"].as_u64(), r["header"]["frames"].as_str()),
        (Some(2), Some("3")),
        "{r}"
    );
    let o = undulate(&["piv", "inspect", "--piv-frame", "5", file]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.trim().lines().count() == 1
            && err.contains("--piv-frame 5: the file holds 3 frames (0 to 2)"),
        "{err}"
    );
}
