//! `undulate export` (issue 13, item 7): array fields in long format read back to the
//! recorded numbers, strings quoted, several topics in one call, Parquet holding the CSV's
//! table with typed columns, bad selections refused.

mod common;

use common::{undulate, undulate_ok};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use undulate::record::mcap_sink::{Channel, McapFile};
use undulate::record::reader::Recording;

/// A 20-step pitch-heave recording of 40 panels in `dir`.
fn recording(dir: &Path) -> PathBuf {
    let out = dir.join("ph.mcap");
    undulate_ok(&[
        "run",
        "pitch-heave",
        "--set",
        "body.N=40",
        "--set",
        "time.steps=20",
        "--out",
        out.to_str().unwrap(),
    ]);
    out
}

/// The rows of a CSV text, parsed by the csv crate (header included).
fn rows(text: &[u8]) -> Vec<Vec<String>> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text)
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect())
        .collect()
}

/// Per message of `topic`: the recorded JSON object.
fn messages(file: &Path, topic: &str) -> Vec<serde_json::Value> {
    let mut out = Vec::new();
    Recording::open(file)
        .unwrap()
        .for_each_message(|t, _, json| {
            if t == topic {
                out.push(json);
            }
            Ok(())
        })
        .unwrap();
    out
}

/// `/loads:sc,dp` in long format: one row per panel and step, and every number parses back
/// to the recorded f64 bit for bit.
#[test]
fn array_fields_round_trip_in_long_format() {
    let dir = tempfile::tempdir().unwrap();
    let file = recording(dir.path());
    let o = undulate_ok(&["export", file.to_str().unwrap(), "--topic", "/loads:sc,dp"]);
    let table = rows(&o.stdout);
    assert_eq!(table[0], ["step", "t", "index", "sc", "dp"]);
    let recorded = messages(&file, "/loads");
    let mut expect = Vec::new();
    for m in &recorded {
        let (sc, dp) = (m["sc"].as_array().unwrap(), m["dp"].as_array().unwrap());
        for (i, (s, p)) in sc.iter().zip(dp).enumerate() {
            expect.push((
                m["step"].as_u64().unwrap(),
                m["t"].as_f64().unwrap(),
                i,
                s.as_f64().unwrap(),
                p.as_f64().unwrap(),
            ));
        }
    }
    let got: Vec<(u64, f64, usize, f64, f64)> = table[1..]
        .iter()
        .map(|r| {
            (
                r[0].parse().unwrap(),
                r[1].parse().unwrap(),
                r[2].parse().unwrap(),
                r[3].parse().unwrap(),
                r[4].parse().unwrap(),
            )
        })
        .collect();
    assert_eq!(recorded.len(), 20);
    assert_eq!(got.len(), 20 * 40, "20 steps of 40 panels");
    let bits = |v: &[(u64, f64, usize, f64, f64)]| -> Vec<(u64, u64, usize, u64, u64)> {
        v.iter()
            .map(|r| (r.0, r.1.to_bits(), r.2, r.3.to_bits(), r.4.to_bits()))
            .collect()
    };
    assert_eq!(bits(&got), bits(&expect));
    // A scalar beside the arrays repeats along the elements.
    let o = undulate_ok(&[
        "export",
        file.to_str().unwrap(),
        "--topic",
        "/loads:cl,gamma",
    ]);
    let table = rows(&o.stdout);
    assert_eq!(table[0], ["step", "t", "index", "cl", "gamma"]);
    assert!(table[1..41].iter().all(|r| r[3] == table[1][3]));
}

/// A string holding a comma and a quote is quoted as CSV does (RFC 4180) and reads back.
#[test]
fn strings_are_quoted() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("notes.mcap");
    let mut mcap = McapFile::create(
        &file,
        &[Channel::json("/notes", "notes", "{\"type\": \"object\"}")],
        ("case", BTreeMap::new()),
    )
    .unwrap();
    let note = "pressure, \"dp\" at the nose";
    let msg = serde_json::json!({"step": 1, "t": 0.5, "note": note, "n": [1.5, 2.5]});
    mcap.write(0, 0.5, msg.to_string().as_bytes()).unwrap();
    mcap.finish().unwrap();
    let o = undulate_ok(&["export", file.to_str().unwrap(), "--topic", "/notes"]);
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    assert_eq!(
        text,
        "step,t,note\n1,0.5,\"pressure, \"\"dp\"\" at the nose\"\n"
    );
    assert_eq!(rows(&o.stdout)[1][2], note);
    let o = undulate_ok(&["export", file.to_str().unwrap(), "--topic", "/notes:note,n"]);
    assert_eq!(
        rows(&o.stdout)[1..],
        [
            ["1", "0.5", "0", note, "1.5"],
            ["1", "0.5", "1", note, "2.5"]
        ]
    );
}

/// `--format parquet`: pandas (pyarrow) reads each table with the CSV export's columns and
/// the same numbers bit for bit; step and index are integers, booleans booleans, strings
/// strings; Parquet to standard output is refused with exit code 2.
#[test]
fn parquet_holds_the_csv_table_with_typed_columns() {
    if !common::required(common::python_has("pyarrow"), "pyarrow") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = recording(dir.path());
    let notes = dir.path().join("notes.mcap");
    let mut mcap = McapFile::create(
        &notes,
        &[Channel::json("/notes", "notes", "{\"type\": \"object\"}")],
        ("case", BTreeMap::new()),
    )
    .unwrap();
    for (step, flag) in [(1, true), (2, false)] {
        let msg = serde_json::json!({"step": step, "t": 0.5 * step as f64, "note": "a, \"b\"", "flag": flag});
        mcap.write(0, 0.5, msg.to_string().as_bytes()).unwrap();
    }
    mcap.finish().unwrap();
    let selections = ["/loads:sc,dp,gamma,cl", "/body:s,x", "/recoil"];
    let (pq, csv) = (dir.path().join("pq"), dir.path().join("csv"));
    for (format, out) in [("parquet", &pq), ("csv", &csv)] {
        let mut args = vec!["export", file.to_str().unwrap()];
        for s in selections {
            args.extend(["--topic", s]);
        }
        args.extend(["--format", format, "--out", out.to_str().unwrap()]);
        undulate_ok(&args);
        let to = out.join(format!("notes.{format}"));
        undulate_ok(&[
            "export",
            notes.to_str().unwrap(),
            "--topic",
            "/notes",
            "--format",
            format,
            "--out",
            to.to_str().unwrap(),
        ]);
    }
    let o = std::process::Command::new("python3")
        .args([
            "tests/python/read_parquet.py",
            pq.to_str().unwrap(),
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for (table, rows) in [
        ("loads", 20 * 40),
        ("body", 20 * 41),
        ("recoil", 20),
        ("notes", 2),
    ] {
        assert_eq!(r[table]["rows"], rows, "{r}");
        assert_eq!(r[table]["same"], true, "{table}: {r}");
    }
    let types = |t: &str| r[t]["dtypes"].clone();
    assert_eq!(types("loads")["step"], "int64", "{r}");
    assert_eq!(types("loads")["index"], "int64", "{r}");
    assert_eq!(types("loads")["dp"], "float64", "{r}");
    assert_eq!(types("notes")["flag"], "bool", "{r}");
    assert_ne!(types("notes")["note"], "float64", "{r}");
    let o = undulate(&[
        "export",
        file.to_str().unwrap(),
        "--topic",
        "/loads",
        "--format",
        "parquet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("--out"), "{err}");
}

/// Two topics in one call write one file each, the same bytes as one topic a call.
#[test]
fn several_topics_in_one_call() {
    let dir = tempfile::tempdir().unwrap();
    let file = recording(dir.path());
    let f = file.to_str().unwrap();
    let out = dir.path().join("tables");
    undulate_ok(&[
        "export",
        f,
        "--topic",
        "/loads:t,cl,ct",
        "--topic",
        "/body:s,x",
        "--topic",
        "/recoil",
        "--out",
        out.to_str().unwrap(),
    ]);
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["body.csv", "loads.csv", "recoil.csv"]);
    for (selection, name, lines) in [
        ("/loads:t,cl,ct", "loads.csv", 21),
        ("/body:s,x", "body.csv", 1 + 20 * 41),
        ("/recoil", "recoil.csv", 21),
    ] {
        let alone = undulate(&["export", f, "--topic", selection]);
        let written = std::fs::read(out.join(name)).unwrap();
        assert_eq!(written, alone.stdout, "{name}");
        assert_eq!(rows(&written).len(), lines, "{name}");
    }
}

/// A topic or field that is not there, arrays of different lengths together, several
/// topics to standard output: exit 2, one line naming it, nothing written.
#[test]
fn bad_selections_exit_2_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let file = recording(dir.path());
    let f = file.to_str().unwrap();
    let out = dir.path().join("tables");
    let o_ = out.to_str().unwrap();
    for (args, says) in [
        (vec!["--topic", "/lods"], "no messages on topic /lods"),
        (
            vec!["--topic", "/loads:t,cll"],
            "topic /loads has no field 'cll'",
        ),
        (vec!["--fields", "t,cll"], "topic /loads has no field 'cll'"),
        (
            vec![
                "--topic",
                "/loads",
                "--topic",
                "/recoil:r_z,oops",
                "--out",
                o_,
            ],
            "topic /recoil has no field 'oops'",
        ),
        (
            vec!["--topic", "/body:x,xc"],
            "differ in length (x: 41, xc: 40)",
        ),
        (
            vec!["--topic", "/loads", "--topic", "/recoil"],
            "several topics are exported into a directory",
        ),
        (vec!["--topic", "loads"], "a topic name starts with '/'"),
    ] {
        let mut all = vec!["export", f];
        all.extend(&args);
        let o = undulate(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(says) && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
        assert!(o.stdout.is_empty(), "{args:?}");
        assert!(
            !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
            "{args:?}"
        );
    }
}
