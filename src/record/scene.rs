//! The Foxglove scene: the body, the wake and the body frame in Foxglove's well-known schemas
//! (protobuf, from the `foxglove` crate), beside the data topics, so that Foxglove's 3D panel
//! shows the swimmer. The lab frame is `lab` (X, Y, Z as DESIGN.md: swimming in -X, lateral
//! Z, span Y); a 2D body is drawn in the X-Z plane (Y = 0).

use super::mcap_sink::{Channel, OMITTED_WHEN_ZERO, log_time};
use super::topics::{Encoding, TOPICS, Topic};
use super::{Due, StepRecord, TopicId};
use foxglove::Encode;
use foxglove::messages::{
    Color, FrameTransform, LinePrimitive, PackedElementField, PointCloud, Pose, Quaternion,
    SceneEntity, SceneUpdate, Timestamp, Vector3, line_primitive, packed_element_field,
};
use std::collections::BTreeMap;

/// The lab frame: at rest with the fluid at infinity.
pub const LAB: &str = "lab";
/// The body frame: origin (-U t + R_X, 0, R), turned by the recoil rotation Theta (eq 3.13).
pub const BODY: &str = "body";

/// A scene topic: its name, the data topic whose output schedule it follows, its schema and
/// how its message is drawn from a step record.
pub struct SceneTopic {
    pub topic: &'static str,
    pub follows: TopicId,
    pub schema: foxglove::Schema,
    draw: fn(&Scene, &StepRecord) -> Vec<u8>,
}

impl SceneTopic {
    /// Its MCAP channel (protobuf messages, a FileDescriptorSet schema).
    pub fn channel(&self) -> Channel<'_> {
        Channel {
            topic: self.topic,
            schema_name: &self.schema.name,
            schema_encoding: &self.schema.encoding,
            schema: &self.schema.data,
            message_encoding: "protobuf",
            metadata: BTreeMap::new(),
        }
    }
}

fn scene_topic<T: Encode>(
    topic: &'static str,
    follows: TopicId,
    draw: fn(&Scene, &StepRecord) -> Vec<u8>,
) -> SceneTopic {
    SceneTopic {
        topic,
        follows,
        schema: T::get_schema().expect("Foxglove's well-known types have schemas"),
        draw,
    }
}

/// The scene topics, in channel order (after the data topics).
pub fn topics() -> [SceneTopic; 3] {
    [
        scene_topic::<SceneUpdate>("/scene/body", TopicId::Body, |_, s| encoded(&body(s))),
        scene_topic::<PointCloud>("/scene/wake", TopicId::Wake, |_, s| encoded(&wake(s))),
        scene_topic::<FrameTransform>("/scene/body_frame", TopicId::Body, |scene, s| {
            encoded(&scene.body_frame(s))
        }),
    ]
}

/// Every data topic with its schema in `encoding`.
pub fn data_schemas(encoding: Encoding) -> Vec<(Topic, Vec<u8>)> {
    TOPICS
        .iter()
        .map(|t| (*t, t.id.schema_data(encoding)))
        .collect()
}

/// Builds the scene messages of a step record (and, beside them, the data topics' own).
pub struct Scene {
    /// Swimming speed U of the body frame in -X.
    speed: f64,
    topics: [SceneTopic; 3],
}

/// A message encoded as protobuf.
fn encoded<T: Encode>(m: &T) -> Vec<u8> {
    let mut buf = Vec::new();
    m.encode(&mut buf).expect("a Vec grows as needed");
    buf
}

/// The step's time as a Foxglove timestamp (the messages' log time).
fn timestamp(t: f64) -> Timestamp {
    let ns = log_time(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

impl Scene {
    /// The scene of a body frame swimming at `speed` in -X.
    pub fn new(speed: f64) -> Self {
        Scene {
            speed,
            topics: topics(),
        }
    }

    /// The channels of a recording of `undulate run`: the data topics in `encoding` with
    /// their schemas (`data`, as [`data_schemas`] gives them), then the scene.
    pub fn channels<'a>(&'a self, data: &'a [(Topic, Vec<u8>)], e: Encoding) -> Vec<Channel<'a>> {
        data.iter()
            .map(|(t, schema)| {
                let omitted = t.id.proto().omitted_when_zero().join(",");
                let metadata = match e {
                    Encoding::Protobuf if !omitted.is_empty() => {
                        BTreeMap::from([(OMITTED_WHEN_ZERO.to_string(), omitted)])
                    }
                    _ => BTreeMap::new(),
                };
                Channel {
                    topic: t.topic,
                    schema_name: t.schema_name,
                    schema_encoding: e.schema_encoding(),
                    schema,
                    message_encoding: e.message_encoding(),
                    metadata,
                }
            })
            .chain(self.topics.iter().map(SceneTopic::channel))
            .collect()
    }

    /// The step's messages due on those channels and `wanted`: channel index and payload
    /// (the data topics in `e`).
    pub fn messages(
        &self,
        step: &StepRecord,
        due: &Due,
        e: Encoding,
        wanted: impl Fn(usize) -> bool,
    ) -> anyhow::Result<Vec<(usize, Vec<u8>)>> {
        let mut out = Vec::new();
        for t in TOPICS
            .iter()
            .filter(|t| due.get(t.id) && wanted(t.id as usize))
        {
            if let Some(data) = step.encoded(t.id, e) {
                out.push((t.id as usize, data?));
            }
        }
        for (i, t) in self.topics.iter().enumerate() {
            if due.get(t.follows) && wanted(TOPICS.len() + i) {
                out.push((TOPICS.len() + i, (t.draw)(self, step)));
            }
        }
        Ok(out)
    }

    /// The body frame in the lab frame: translation (-U t + R_X, 0, R) and the rotation Theta,
    /// which turns (X, Z) to (X cos - Z sin, X sin + Z cos): about +Y by -Theta.
    fn body_frame(&self, step: &StepRecord) -> FrameTransform {
        let (t, r) = (step.t(), &step.recoil);
        let half = 0.5 * r.theta;
        FrameTransform {
            timestamp: Some(timestamp(t)),
            parent_frame_id: LAB.into(),
            child_frame_id: BODY.into(),
            translation: Some(Vector3 {
                x: -self.speed * t + r.r_x,
                y: 0.0,
                z: r.r_z,
            }),
            rotation: Some(Quaternion {
                x: 0.0,
                y: -half.sin(),
                z: 0.0,
                w: half.cos(),
            }),
        }
    }
}

/// The body as a scene entity in the lab frame: the midline (a 3D body's centre section) as a
/// line strip through its nodes, and a 3D body's panel edges on the half body as a line list.
fn body(step: &StepRecord) -> SceneUpdate {
    let b = &step.body;
    let section = b.section();
    let points = (section.x.iter().zip(&section.z))
        .map(|(&x, &z)| foxglove::messages::Point3 { x, y: 0.0, z })
        .collect();
    let line = |r#type: line_primitive::Type, thickness, points, b| LinePrimitive {
        r#type: r#type as i32,
        pose: Some(identity()),
        thickness,
        scale_invariant: true,
        points,
        color: Some(Color {
            r: 0.1,
            g: 0.5,
            b,
            a: 1.0,
        }),
        ..Default::default()
    };
    let mut lines = vec![line(line_primitive::Type::LineStrip, 3.0, points, 0.9)];
    if b.n_span > 0 {
        let edges = panel_edges(b);
        lines.push(line(line_primitive::Type::LineList, 1.0, edges, 0.6));
    }
    SceneUpdate {
        entities: vec![SceneEntity {
            timestamp: Some(timestamp(step.t())),
            frame_id: LAB.into(),
            id: "body".into(),
            lines,
            ..Default::default()
        }],
        ..Default::default()
    }
}

/// The edges of a 3D body's panels, pairs of node points: along the span on every node row,
/// along the chord on every strip edge.
fn panel_edges(b: &crate::record::Body) -> Vec<foxglove::messages::Point3> {
    let (rows, cols) = (b.n_chord as usize + 1, b.n_span as usize + 1);
    let node = |i: usize, j: usize| {
        let k = i * cols + j;
        foxglove::messages::Point3 {
            x: b.x[k],
            y: b.y[k],
            z: b.z[k],
        }
    };
    let spanwise = (0..rows).flat_map(|i| (1..cols).flat_map(move |j| [(i, j - 1), (i, j)]));
    let chordwise = (1..rows).flat_map(|i| (0..cols).flat_map(move |j| [(i - 1, j), (i, j)]));
    spanwise.chain(chordwise).map(|(i, j)| node(i, j)).collect()
}

/// The pose of a frame's own origin.
fn identity() -> Pose {
    Pose {
        position: Some(Vector3::default()),
        orientation: Some(Quaternion {
            w: 1.0,
            ..Default::default()
        }),
    }
}

/// Fields of a wake point: X, Y (0 in 2D), Z and its circulation Gamma, f32 each: the scene
/// is for the eye (the numbers are in `/wake`, f64), and half the bytes of f64 halve what the
/// writer compresses for it.
const WAKE_FIELDS: [&str; 4] = ["x", "y", "z", "gamma"];

/// Each free vortex as (X, Y, Z, Gamma): in 2D the points at Y = 0; of a 3D wake, each
/// ring's centre (the mean of its corners) with its strength.
fn wake_points(w: &crate::record::Wake) -> Vec<[f64; 4]> {
    if w.n_span == 0 {
        return (0..w.gamma.len())
            .map(|k| [w.x[k], 0.0, w.z[k], w.gamma[k]])
            .collect();
    }
    let cols = w.n_span as usize;
    let mean = |v: &[f64], r: usize, c: usize| {
        let k = r * (cols + 1) + c;
        0.25 * (v[k] + v[k + 1] + v[k + cols + 1] + v[k + cols + 2])
    };
    (0..w.gamma.len())
        .map(|k| {
            let (r, c) = (k / cols, k % cols);
            [
                mean(&w.x, r, c),
                mean(&w.y, r, c),
                mean(&w.z, r, c),
                w.gamma[k],
            ]
        })
        .collect()
}

/// The free vortices as a point cloud in the lab frame, each point carrying its Gamma (colour
/// the points by `gamma` in the 3D panel).
fn wake(step: &StepRecord) -> PointCloud {
    let points = wake_points(&step.wake);
    let mut data = Vec::with_capacity(points.len() * 4 * WAKE_FIELDS.len());
    for v in points.iter().flatten() {
        data.extend_from_slice(&(*v as f32).to_le_bytes());
    }
    PointCloud {
        timestamp: Some(timestamp(step.t())),
        frame_id: LAB.into(),
        pose: Some(identity()),
        point_stride: 4 * WAKE_FIELDS.len() as u32,
        fields: WAKE_FIELDS
            .iter()
            .enumerate()
            .map(|(i, name)| PackedElementField {
                name: (*name).into(),
                offset: 4 * i as u32,
                r#type: packed_element_field::NumericType::Float32 as i32,
            })
            .collect(),
        data: data.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{Body, Wake};

    /// One panel of a 3D body (corners (0, 0, 0), (0, 2, 0), (1, 0, 0), (1, 2, 0)): four
    /// edges; one wake ring on the same corners: one point at its centre with its Gamma.
    #[test]
    fn a_lattice_draws_its_panel_edges_and_ring_centres() {
        let (x, y, z) = (
            vec![0.0, 0.0, 1.0, 1.0],
            vec![0.0, 2.0, 0.0, 2.0],
            vec![0.0; 4],
        );
        let body = Body {
            x: x.clone(),
            y: y.clone(),
            z: z.clone(),
            n_chord: 1,
            n_span: 1,
            ..Default::default()
        };
        let edges: Vec<[f64; 3]> = panel_edges(&body).iter().map(|p| [p.x, p.y, p.z]).collect();
        assert_eq!(
            edges,
            [
                [0.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 2.0, 0.0],
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [1.0, 2.0, 0.0],
            ]
        );
        let wake = Wake {
            x,
            y,
            z,
            gamma: vec![0.3],
            n_rows: 1,
            n_span: 1,
            ..Default::default()
        };
        assert_eq!(wake_points(&wake), [[0.5, 1.0, 0.0, 0.3]]);
    }
}
