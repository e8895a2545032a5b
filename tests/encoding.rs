//! `--encoding protobuf`: a recording that Python decodes (mcap-protobuf-support, the schemas
//! in the file) to the same numbers as the JSON recording of the same run, bit for bit.

mod common;

use common::undulate;
use std::path::Path;
use std::process::Command;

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
