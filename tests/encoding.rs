//! `--encoding protobuf`: a recording that Python decodes (mcap-protobuf-support, the schemas
//! in the file) to the same numbers as the JSON recording of the same run, bit for bit, and
//! that this program's own readers read as they read the JSON one.

mod common;

use common::{undulate, undulate_ok};
use std::path::Path;
use std::process::Command;
use undulate::record::reader::{Item, Recording};

fn saithe(out: &Path, encoding: &str) {
    let o = undulate(&[
        "run",
        "saithe-2d",
        "--set",
        "time.periods=1",
        "--encoding",
        encoding,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn protobuf_decodes_to_the_json_numbers_bit_for_bit() {
    if !common::required(common::python_has("mcap_protobuf"), "mcap-protobuf-support") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (json, proto) = (dir.path().join("j.mcap"), dir.path().join("p.mcap"));
    saithe(&json, "json");
    saithe(&proto, "protobuf");
    let o = Command::new("python3")
        .args([
            "tests/python/compare_encodings.py",
            json.to_str().unwrap(),
            proto.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["n_differ"], 0, "{r}");
    assert_eq!(r["counts"][0], r["counts"][1], "{r}");
    let total: u64 = r["counts"][0]
        .as_object()
        .unwrap()
        .values()
        .map(|n| n.as_u64().unwrap())
        .sum();
    assert_eq!(r["compared"], total);
    for t in ["/body", "/wake", "/loads", "/recoil"] {
        assert!(r["counts"][0][t].as_u64().unwrap() > 10, "{t}: {r}");
    }
    assert_eq!(
        r["encodings"][0],
        serde_json::json!([["jsonschema", "json"]])
    );
    assert_eq!(
        r["encodings"][1],
        serde_json::json!([["protobuf", "protobuf"]])
    );
}

/// Every message of every data topic, as this program's reader hands it out: topic, log
/// time and JSON bytes.
fn data_messages(path: &Path) -> Vec<(String, u64, Vec<u8>)> {
    let mut out = Vec::new();
    Recording::open(path)
        .unwrap()
        .for_each(|item| {
            if let Item::Message {
                topic,
                json: true,
                log_time,
                data,
                ..
            } = item
            {
                out.push((topic.to_string(), log_time, data.to_vec()));
            }
            Ok(())
        })
        .unwrap();
    out
}

/// The Rust reader reads a protobuf recording (drag and beam topics with boolean and empty
/// arrays included) into the very JSON bytes of the JSON recording, message by message; so
/// `export` writes the same tables from both and `plot` draws from either.
#[test]
fn the_rust_reader_reads_protobuf_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    for encoding in ["json", "protobuf"] {
        undulate_ok(&[
            "run",
            "eel-beam",
            "--set",
            "time.periods=1.2",
            "--encoding",
            encoding,
            "--out",
            &path(&format!("{encoding}.mcap")),
        ]);
    }
    let (json, proto) = (
        data_messages(dir.path().join("json.mcap").as_path()),
        data_messages(dir.path().join("protobuf.mcap").as_path()),
    );
    let topics: std::collections::BTreeSet<&str> = json.iter().map(|m| m.0.as_str()).collect();
    for t in ["/body", "/wake", "/loads", "/recoil", "/drag", "/beam"] {
        assert!(topics.contains(t), "{t} missing: {topics:?}");
    }
    assert_eq!(json.len(), proto.len());
    let differ = json.iter().zip(&proto).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "{differ} of {} messages differ", json.len());
    for encoding in ["json", "protobuf"] {
        let out = path(&format!("{encoding}-csv"));
        undulate_ok(&[
            "export",
            &path(&format!("{encoding}.mcap")),
            "--topic",
            "/drag",
            "--topic",
            "/beam",
            "--out",
            &out,
        ]);
    }
    for file in ["drag.csv", "beam.csv"] {
        let read = |encoding: &str| {
            std::fs::read(dir.path().join(format!("{encoding}-csv")).join(file)).unwrap()
        };
        assert_eq!(read("json"), read("protobuf"), "{file}");
    }
    let figures = path("figures");
    undulate_ok(&["plot", &path("protobuf.mcap"), "--out", &figures]);
    assert!(std::fs::read_dir(&figures).unwrap().count() > 3);
}
