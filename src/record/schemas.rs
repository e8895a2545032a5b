//! JSON Schemas of the message types, one file per topic under `schemas/`.

use super::messages::{Beam, Body, Drag, Loads, Recoil, Wake};
use schemars::{JsonSchema, schema_for};
use std::path::Path;

/// A topic of the recording: its name, schema name and schema text.
pub struct Topic {
    pub topic: &'static str,
    pub schema_name: &'static str,
    pub file: &'static str,
}

pub const BODY: Topic = Topic {
    topic: "/body",
    schema_name: "undulate.Body",
    file: "body.json",
};
pub const WAKE: Topic = Topic {
    topic: "/wake",
    schema_name: "undulate.Wake",
    file: "wake.json",
};
pub const LOADS: Topic = Topic {
    topic: "/loads",
    schema_name: "undulate.Loads",
    file: "loads.json",
};

fn pretty<T: JsonSchema>() -> String {
    serde_json::to_string_pretty(&schema_for!(T)).expect("schemas serialise") + "\n"
}

pub const RECOIL: Topic = Topic {
    topic: "/recoil",
    schema_name: "undulate.Recoil",
    file: "recoil.json",
};

pub const DRAG: Topic = Topic {
    topic: "/drag",
    schema_name: "undulate.Drag",
    file: "drag.json",
};

pub const BEAM: Topic = Topic {
    topic: "/beam",
    schema_name: "undulate.Beam",
    file: "beam.json",
};

/// Every topic with its generated schema text.
pub fn all() -> Vec<(Topic, String)> {
    vec![
        (BODY, pretty::<Body>()),
        (WAKE, pretty::<Wake>()),
        (LOADS, pretty::<Loads>()),
        (RECOIL, pretty::<Recoil>()),
        (DRAG, pretty::<Drag>()),
        (BEAM, pretty::<Beam>()),
    ]
}

/// Writes every schema into `dir` (the `undulate schemas` command).
pub fn write_all(dir: &Path) -> std::io::Result<Vec<String>> {
    std::fs::create_dir_all(dir)?;
    all()
        .into_iter()
        .map(|(topic, text)| {
            let path = dir.join(topic.file);
            std::fs::write(&path, text)?;
            Ok(path.display().to_string())
        })
        .collect()
}
