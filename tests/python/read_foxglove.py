"""Reads an undulate recording as Foxglove's own libraries do and prints a JSON report.

Python `mcap` reads the file; mcap-protobuf-support decodes the scene with the schemas the file
carries, and foxglove-schemas-protobuf (Foxglove's published classes) parses the same bytes
again. The report: each channel's schema name, the messages decoded per topic, the timeline
(first message, first chunk, statistics) and, per scene topic, how many messages differ from
the data they draw (the /body midline, the /wake vortices and Gamma, the /recoil frame)."""
import json
import math
import struct
import sys
from collections import Counter

from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.PointCloud_pb2 import PointCloud
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf.json_format import MessageToDict
from mcap.decoder import DecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

FOXGLOVE = {
    "foxglove.SceneUpdate": SceneUpdate,
    "foxglove.PointCloud": PointCloud,
    "foxglove.FrameTransform": FrameTransform,
}


class JsonDecoderFactory(DecoderFactory):
    """The data topics written with `--encoding json`."""

    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


def as_dict(value):
    """A data message as a dict: JSON as decoded, protobuf field by field (repeated as lists)."""
    if isinstance(value, dict):
        return value
    out = {}
    for field in value.DESCRIPTOR.fields:
        v = getattr(value, field.name)
        repeated = getattr(field, "is_repeated", None)
        repeated = repeated if repeated is not None else field.label == field.LABEL_REPEATED
        out[field.name] = list(v) if repeated else v
    return out


def midline(m):
    """The scene body's line-strip points as (x, z) lists, checking y = 0 (2D)."""
    (entity,) = m.entities
    (line,) = entity.lines
    assert entity.frame_id == "lab" and all(p.y == 0.0 for p in line.points)
    return [p.x for p in line.points], [p.z for p in line.points]


def cloud(m):
    """The scene wake's points as x, z and gamma lists (fields x, y, z, gamma: f32)."""
    names = [(f.name, f.offset, f.type) for f in m.fields]
    assert names == [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("gamma", 12, 7)], names
    pts = list(struct.iter_unpack("<4f", m.data))
    assert m.point_stride == 16 and all(p[1] == 0.0 for p in pts)
    return [p[0] for p in pts], [p[2] for p in pts], [p[3] for p in pts]


def single(values):
    """Values rounded to f32 as the scene stores them (read back as Python floats)."""
    return [struct.unpack("<f", struct.pack("<f", v))[0] for v in values]


with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[ProtobufDecoderFactory(), JsonDecoderFactory()])
    summary = reader.get_summary()
    schemas = {
        c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()
    }
    decoded, data, scene = Counter(), {}, []
    first = None
    for schema, channel, message, value in reader.iter_decoded_messages(log_time_order=False):
        first = message.log_time if first is None else first
        decoded[channel.topic] += 1
        typed = FOXGLOVE.get(schema.name)
        if typed is None:
            data[(channel.topic, message.log_time)] = as_dict(value)
            continue
        again = typed.FromString(message.data)
        same = MessageToDict(again) == MessageToDict(value)
        assert same, f"{channel.topic}: the two decoders disagree"
        scene.append((channel.topic, message.log_time, again))
    differ = Counter({t: 0 for t in ("/scene/body", "/scene/wake", "/scene/body_frame")})
    for topic, t, m in scene:
        stamp = (m.entities[0] if topic == "/scene/body" else m).timestamp
        stamp = stamp.seconds * 10**9 + stamp.nanos
        if topic == "/scene/body":
            b = data[("/body", t)]
            same = midline(m) == (b["x"], b["z"])
        elif topic == "/scene/wake":
            w = data[("/wake", t)]
            same = m.frame_id == "lab" and cloud(m) == tuple(
                single(w[k]) for k in ("x", "z", "gamma")
            )
        else:
            r = data[("/recoil", t)]
            same = (
                (m.parent_frame_id, m.child_frame_id) == ("lab", "body")
                and m.translation.z == r["r_z"]
                and m.rotation.y == -math.sin(0.5 * r["theta"])
            )
        differ[topic] += int(not (same and stamp == t))
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    print(json.dumps({
        "schemas": schemas,
        "decoded": decoded,
        "statistics": {
            summary.channels[i].topic: n
            for i, n in summary.statistics.channel_message_counts.items()
        },
        "differ": differ,
        "first_message_time": first,
        "first_chunk_start": chunks[0].message_start_time,
        "statistics_start": summary.statistics.message_start_time,
        "chunk_starts_zero": sum(c.message_start_time == 0 for c in chunks),
    }))
