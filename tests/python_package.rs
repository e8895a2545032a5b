//! The Python package in python/ (issue 13, item 5): every topic of every built-in case,
//! read into xarray by `undulate.open(...).dataset(topic)`, equals the messages the Rust
//! reader decodes, number for number (f64 ==); its DataFrame and long table of /loads equal
//! `undulate export`; the case dict holds the recorded dt and steps.

mod common;

use common::{python_has, required, undulate_ok};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use undulate::case::{BUILTIN, Case};
use undulate::record::reader::Recording;

/// Writes DIR/NAME.json: per topic, the messages as the Rust reader decodes them.
fn reference(file: &Path, json: &Path) {
    let mut topics: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
    Recording::open(file)
        .unwrap()
        .for_each_message(|topic, _, msg| {
            topics.entry(topic.to_string()).or_default().push(msg);
            Ok(())
        })
        .unwrap();
    std::fs::write(json, serde_json::to_vec(&topics).unwrap()).unwrap();
}

#[test]
fn python_package_reads_every_topic_of_every_builtin_case() {
    let has = ["numpy", "pandas", "xarray", "mcap"]
        .iter()
        .all(|m| python_has(m));
    if !required(has, "numpy, pandas, xarray and mcap for the Python package") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut names = Vec::new();
    let mut expect_topics: BTreeMap<String, u64> = BTreeMap::new();
    for (name, _) in BUILTIN {
        let case = Case::load(name, &[]).unwrap();
        let steps = format!("time.steps={}", common::steps_past_switch_ons(&case, 5));
        let file = dir.path().join(format!("{name}.mcap"));
        let f = file.to_str().unwrap();
        undulate_ok(&["run", name, "--set", &steps, "--out", f]);
        reference(&file, &dir.path().join(format!("{name}.json")));
        for (selection, suffix) in [("/loads", "loads"), ("/loads:sc,dp", "dp")] {
            let csv = dir.path().join(format!("{name}.{suffix}.csv"));
            undulate_ok(&[
                "export",
                f,
                "--topic",
                selection,
                "--out",
                csv.to_str().unwrap(),
            ]);
        }
        // The data topics: the package leaves the Foxglove scene (`/scene/*`) to Foxglove.
        for topic in Recording::open(&file).unwrap().health().counts.keys() {
            if !topic.starts_with("/scene/") {
                *expect_topics.entry(topic.clone()).or_default() += 1;
            }
        }
        names.push(*name);
    }
    let o = Command::new("python3")
        .arg("tests/python/read_package.py")
        .arg(dir.path())
        .args(&names)
        .env("PYTHONPATH", "python")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["mismatches"], serde_json::json!([]), "{report}");
    let topics: BTreeMap<String, u64> = serde_json::from_value(report["topics"].clone()).unwrap();
    assert_eq!(topics, expect_topics, "topics read per case");
    for t in ["/body", "/wake", "/loads", "/recoil", "/drag", "/beam"] {
        assert!(topics.contains_key(t), "no built-in case exercised {t}");
    }
    let compared = report["compared"].as_u64().unwrap();
    eprintln!("Python package: {compared} values equal to the Rust reader's and export's");
    assert!(compared > 100_000, "{report}");
}
