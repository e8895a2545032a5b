//! The registry of topics: each topic's name, schema, case key for its output schedule, and
//! how a step record's message is written and read back. Adding a topic touches this file
//! (and the message type in `messages`); the MCAP writer, replay, the schemas command and the
//! schedules all go through it.

use super::messages::{
    Beam, Body, Drag, FloatFields, Floats, Loads, Recoil, StepRecord, Swim, Wake,
};
use super::protobuf;
use schemars::{JsonSchema, schema_for};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The topics, in channel order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TopicId {
    Body,
    Wake,
    Loads,
    Recoil,
    Drag,
    Beam,
    Swim,
}

/// A topic of the recording.
#[derive(Clone, Copy, Debug)]
pub struct Topic {
    pub id: TopicId,
    pub topic: &'static str,
    pub schema_name: &'static str,
    /// Schema file under `schemas/`.
    pub file: &'static str,
    /// Key of the `[output]` case section that sets how often it is written.
    pub every: &'static str,
}

const fn topic(
    id: TopicId,
    topic: &'static str,
    schema_name: &'static str,
    file: &'static str,
    every: &'static str,
) -> Topic {
    Topic {
        id,
        topic,
        schema_name,
        file,
        every,
    }
}

pub const TOPICS: [Topic; 7] = [
    topic(
        TopicId::Body,
        "/body",
        "undulate.Body",
        "body.json",
        "body_every",
    ),
    topic(
        TopicId::Wake,
        "/wake",
        "undulate.Wake",
        "wake.json",
        "wake_every",
    ),
    topic(
        TopicId::Loads,
        "/loads",
        "undulate.Loads",
        "loads.json",
        "loads_every",
    ),
    topic(
        TopicId::Recoil,
        "/recoil",
        "undulate.Recoil",
        "recoil.json",
        "recoil_every",
    ),
    topic(
        TopicId::Drag,
        "/drag",
        "undulate.Drag",
        "drag.json",
        "drag_every",
    ),
    topic(
        TopicId::Beam,
        "/beam",
        "undulate.Beam",
        "beam.json",
        "beam_every",
    ),
    topic(
        TopicId::Swim,
        "/swim",
        "undulate.Swim",
        "swim.json",
        "swim_every",
    ),
];

impl TopicId {
    pub fn spec(self) -> &'static Topic {
        &TOPICS[self as usize]
    }

    /// The topic named `name` ("/body", ...).
    pub fn named(name: &str) -> Option<TopicId> {
        TOPICS.iter().find(|t| t.topic == name).map(|t| t.id)
    }

    /// The protobuf description of its messages.
    pub fn proto(self) -> protobuf::Descriptor {
        match self {
            TopicId::Body => protobuf::descriptor::<Body>(),
            TopicId::Wake => protobuf::descriptor::<Wake>(),
            TopicId::Loads => protobuf::descriptor::<Loads>(),
            TopicId::Recoil => protobuf::descriptor::<Recoil>(),
            TopicId::Drag => protobuf::descriptor::<Drag>(),
            TopicId::Beam => protobuf::descriptor::<Beam>(),
            TopicId::Swim => protobuf::descriptor::<Swim>(),
        }
    }

    /// The schema of its messages in `encoding`: the JSON Schema text or the protobuf
    /// FileDescriptorSet.
    pub fn schema_data(self, encoding: Encoding) -> Vec<u8> {
        match encoding {
            Encoding::Json => self.schema().into_bytes(),
            Encoding::Protobuf => self.proto().file_descriptor_set(),
        }
    }

    /// The JSON Schema of its messages.
    pub fn schema(self) -> String {
        match self {
            TopicId::Body => schema_text::<Body>(),
            TopicId::Wake => schema_text::<Wake>(),
            TopicId::Loads => schema_text::<Loads>(),
            TopicId::Recoil => schema_text::<Recoil>(),
            TopicId::Drag => schema_text::<Drag>(),
            TopicId::Beam => schema_text::<Beam>(),
            TopicId::Swim => schema_text::<Swim>(),
        }
    }
}

/// The value a reader takes for a field `topic`'s messages leave out when empty (the 3D
/// fields of a 2D message, or of an empty 3D wake): an empty array or zero; None for a
/// field that is never left out, or no such topic.
pub fn omitted_value(topic: &str, field: &str) -> Option<serde_json::Value> {
    static OMITTED: std::sync::OnceLock<Vec<Vec<(String, serde_json::Value)>>> =
        std::sync::OnceLock::new();
    let omitted = OMITTED.get_or_init(|| {
        TOPICS
            .iter()
            .map(|t| {
                let schema: serde_json::Value =
                    serde_json::from_str(&t.id.schema()).expect("schemas are JSON");
                let required = schema["required"].as_array().cloned().unwrap_or_default();
                let properties = schema["properties"]
                    .as_object()
                    .cloned()
                    .unwrap_or_default();
                properties
                    .into_iter()
                    .filter(|(name, _)| !required.iter().any(|r| r == name))
                    .map(|(name, p)| {
                        let empty = match p["type"].as_str() {
                            Some("array") => serde_json::json!([]),
                            _ => serde_json::json!(0),
                        };
                        (name, empty)
                    })
                    .collect()
            })
            .collect()
    });
    let id = TopicId::named(topic)?;
    omitted[id as usize]
        .iter()
        .find(|(name, _)| name == field)
        .map(|(_, v)| v.clone())
}

/// The pretty JSON Schema of a message type, as `schemas/` holds it.
pub fn schema_text<T: JsonSchema>() -> String {
    serde_json::to_string_pretty(&schema_for!(T)).expect("schemas serialise") + "\n"
}

/// How the data topics' messages are written: protobuf with FileDescriptorSets (the default:
/// half JSON's bytes, a seventh of its writer CPU, decoded three times faster), or JSON with
/// JSON Schemas (`--encoding json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Encoding {
    Json,
    #[default]
    Protobuf,
}

impl Encoding {
    /// The MCAP schema encoding.
    pub fn schema_encoding(self) -> &'static str {
        match self {
            Encoding::Json => "jsonschema",
            Encoding::Protobuf => "protobuf",
        }
    }

    /// The MCAP message encoding.
    pub fn message_encoding(self) -> &'static str {
        match self {
            Encoding::Json => "json",
            Encoding::Protobuf => "protobuf",
        }
    }
}

fn to_json<T: Serialize>(m: &T) -> serde_json::Result<Vec<u8>> {
    serde_json::to_vec(m)
}

fn encode<T: Serialize>(m: &T, encoding: Encoding) -> anyhow::Result<Vec<u8>> {
    Ok(match encoding {
        Encoding::Json => to_json(m)?,
        Encoding::Protobuf => protobuf::encode(m)?,
    })
}

fn from_json<T: for<'a> Deserialize<'a>>(data: &[u8]) -> serde_json::Result<T> {
    serde_json::from_slice(data)
}

impl StepRecord {
    /// The step's message on `topic` in `encoding`, if the step has one.
    pub fn encoded(&self, topic: TopicId, e: Encoding) -> Option<anyhow::Result<Vec<u8>>> {
        match topic {
            TopicId::Body => Some(encode(&self.body, e)),
            TopicId::Wake => Some(encode(&self.wake, e)),
            TopicId::Loads => Some(encode(&self.loads, e)),
            TopicId::Recoil => Some(encode(&self.recoil, e)),
            TopicId::Drag => self.drag.as_ref().map(|m| encode(m, e)),
            TopicId::Beam => self.beam.as_ref().map(|m| encode(m, e)),
            TopicId::Swim => self.swim.as_ref().map(|m| encode(m, e)),
        }
    }

    /// The step's message on `topic` as JSON, if the step has one.
    pub fn json(&self, topic: TopicId) -> Option<anyhow::Result<Vec<u8>>> {
        self.encoded(topic, Encoding::Json)
    }

    /// The floating-point fields of the step's message on `topic`, if the step has one.
    pub fn floats(&self, topic: TopicId) -> Option<FloatFields<'_>> {
        match topic {
            TopicId::Body => Some(self.body.floats()),
            TopicId::Wake => Some(self.wake.floats()),
            TopicId::Loads => Some(self.loads.floats()),
            TopicId::Recoil => Some(self.recoil.floats()),
            TopicId::Drag => self.drag.as_ref().map(Floats::floats),
            TopicId::Beam => self.beam.as_ref().map(Floats::floats),
            TopicId::Swim => self.swim.as_ref().map(Floats::floats),
        }
    }

    /// The first field of any message that is not a finite number, as "/topic.field[i]".
    pub fn first_non_finite(&self) -> Option<String> {
        TOPICS.iter().find_map(|t| {
            self.floats(t.id)?.into_iter().find_map(|(name, v, array)| {
                let i = v.iter().position(|x| !x.is_finite())?;
                Some(if array {
                    format!("{}.{name}[{i}]", t.topic)
                } else {
                    format!("{}.{name}", t.topic)
                })
            })
        })
    }

    /// Sets the step's message on `topic` from its JSON.
    pub fn set_json(&mut self, topic: TopicId, data: &[u8]) -> serde_json::Result<()> {
        match topic {
            TopicId::Body => self.body = from_json(data)?,
            TopicId::Wake => self.wake = from_json(data)?,
            TopicId::Loads => self.loads = from_json(data)?,
            TopicId::Recoil => self.recoil = from_json(data)?,
            TopicId::Drag => self.drag = Some(from_json(data)?),
            TopicId::Beam => self.beam = Some(from_json(data)?),
            TopicId::Swim => self.swim = Some(from_json(data)?),
        }
        Ok(())
    }
}

/// Which topics a sink writes at one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Due([bool; TOPICS.len()]);

impl Due {
    pub const ALL: Due = Due([true; TOPICS.len()]);
    pub const NONE: Due = Due([false; TOPICS.len()]);

    pub fn get(&self, topic: TopicId) -> bool {
        self.0[topic as usize]
    }

    pub fn set(&mut self, topic: TopicId, due: bool) {
        self.0[topic as usize] = due;
    }
}

/// How often each topic is written: every n-th step from the first (steps 1, 1 + n, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Schedule([u64; TOPICS.len()]);

impl Default for Schedule {
    fn default() -> Self {
        Schedule([1; TOPICS.len()])
    }
}

impl Schedule {
    pub fn every(mut self, topic: TopicId, n: u64) -> Self {
        self.0[topic as usize] = n.max(1);
        self
    }

    /// The topics due at `step` (1 for the first).
    pub fn due(&self, step: u64) -> Due {
        let mut due = Due::NONE;
        for t in &TOPICS {
            due.set(
                t.id,
                step.saturating_sub(1).is_multiple_of(self.0[t.id as usize]),
            );
        }
        due
    }
}

/// Every topic with its generated schema text.
pub fn all() -> Vec<(Topic, String)> {
    TOPICS.iter().map(|t| (*t, t.id.schema())).collect()
}

/// The schemas of the analysis outputs (`undulate field`, `undulate piv compare`): file name
/// under `schemas/` and text.
pub fn analysis() -> Vec<(&'static str, String)> {
    let mut out = vec![("field.json", schema_text::<crate::field::output::Field>())];
    out.extend(crate::piv::report::schemas());
    out
}

/// Every schema file: the recording's topics (JSON Schema, then `.proto`), then the analysis
/// outputs.
pub fn files() -> Vec<(String, String)> {
    let proto = TOPICS
        .iter()
        .map(|t| (t.file.replace(".json", ".proto"), t.id.proto().proto_text()));
    all()
        .into_iter()
        .map(|(t, text)| (t.file.to_string(), text))
        .chain(proto)
        .chain(
            analysis()
                .into_iter()
                .map(|(f, text)| (f.to_string(), text)),
        )
        .collect()
}

/// Writes every schema into `dir` (the `undulate schemas` command).
pub fn write_all(dir: &Path) -> std::io::Result<Vec<String>> {
    std::fs::create_dir_all(dir)?;
    files()
        .into_iter()
        .map(|(file, text)| {
            let path = dir.join(file);
            std::fs::write(&path, text)?;
            Ok(path.display().to_string())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The finiteness check sees every number of every message: its field lists equal the
    /// schema's number and number-array properties.
    #[test]
    fn every_float_field_is_checked() {
        let rec = StepRecord {
            drag: Some(Drag::default()),
            beam: Some(Beam::default()),
            swim: Some(Swim::default()),
            ..Default::default()
        };
        for t in &TOPICS {
            let schema: serde_json::Value = serde_json::from_str(&t.id.schema()).unwrap();
            let mut expect: Vec<&str> = schema["properties"]
                .as_object()
                .unwrap()
                .iter()
                .filter(|(_, p)| {
                    p["type"] == "number"
                        || (p["type"] == "array" && p["items"]["type"] == "number")
                })
                .map(|(k, _)| k.as_str())
                .collect();
            let mut got: Vec<&str> = rec.floats(t.id).unwrap().iter().map(|f| f.0).collect();
            expect.sort();
            got.sort();
            assert_eq!(got, expect, "{}", t.topic);
        }
    }

    /// The 3D fields a 2D message leaves out read as empty (zero); the others are never
    /// left out.
    #[test]
    fn omitted_fields_read_as_empty() {
        assert_eq!(omitted_value("/body", "y"), Some(serde_json::json!([])));
        assert_eq!(omitted_value("/wake", "n_rows"), Some(serde_json::json!(0)));
        assert_eq!(omitted_value("/loads", "fz"), Some(serde_json::json!([])));
        assert_eq!(omitted_value("/body", "x"), None);
        assert_eq!(omitted_value("/nothing", "y"), None);
    }

    #[test]
    fn a_nan_is_found_and_named() {
        let mut rec = StepRecord::default();
        assert_eq!(rec.first_non_finite(), None);
        rec.loads.ct = f64::NAN;
        assert_eq!(rec.first_non_finite().as_deref(), Some("/loads.ct"));
        rec.body.x = vec![0.0, f64::INFINITY];
        assert_eq!(rec.first_non_finite().as_deref(), Some("/body.x[1]"));
    }
}
