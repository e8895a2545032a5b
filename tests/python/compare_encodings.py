"""Decodes a JSON and a protobuf recording of the same run with Python `mcap` (JSON with
json.loads, protobuf with mcap-protobuf-support from the schemas in the file) and compares them
message by message, field by field, bit for bit (floats by their IEEE 754 bytes). Prints a JSON
report: messages per topic in each, the encodings, the messages compared, the differences (the
first few) and each file's decode time in seconds."""
import json
import struct
import sys
import time
from collections import Counter

from mcap.decoder import DecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory


class JsonDecoderFactory(DecoderFactory):
    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


def fields(m):
    """A decoded message as a dict: JSON as it is, protobuf by its descriptor's fields
    (every field: proto3 reads a field left out, an empty array, as its zero)."""
    if isinstance(m, dict):
        return m
    out = {}
    for f in m.DESCRIPTOR.fields:
        v = getattr(m, f.name)
        out[f.name] = list(v) if f.is_repeated else v
    return out


def without_empty_extras(m, other):
    """`m` without the fields `other` lacks whose value is empty or zero."""
    return {k: v for k, v in m.items() if k in other or v not in ([], 0)}


def bits(v):
    """A value with its floats as their IEEE 754 bytes (so -0.0 differs from 0.0)."""
    if isinstance(v, list):
        return [bits(x) for x in v]
    if isinstance(v, float):
        return ("f64", struct.pack("<d", v))
    return (type(v).__name__, v)


def read(path):
    """Every data-topic message of a file in file order: (topic, log time, fields), the
    encodings of its data channels, and the decode time."""
    start = time.perf_counter()
    out, encodings = [], set()
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoderFactory(), JsonDecoderFactory()])
        for schema, channel, message, value in reader.iter_decoded_messages(log_time_order=False):
            if channel.topic.startswith("/scene/"):
                continue
            encodings.add((schema.encoding, channel.message_encoding))
            out.append((channel.topic, message.log_time, fields(value)))
    return out, sorted(encodings), time.perf_counter() - start


a, enc_a, time_a = read(sys.argv[1])
b, enc_b, time_b = read(sys.argv[2])
differ = []
for (ta, la, ma), (tb, lb, mb) in zip(a, b):
    # The JSON leaves out the 3D fields of a 2D message (empty, zero); protobuf reads them so.
    ma, mb = without_empty_extras(ma, mb), without_empty_extras(mb, ma)
    if (ta, la) != (tb, lb) or sorted(ma) != sorted(mb):
        differ.append(f"{ta}@{la} against {tb}@{lb}: fields {sorted(ma)} / {sorted(mb)}")
        continue
    for k in ma:
        if bits(ma[k]) != bits(mb[k]):
            differ.append(f"{ta}@{la}.{k}")
print(json.dumps({
    "counts": [Counter(t for t, _, _ in a), Counter(t for t, _, _ in b)],
    "encodings": [enc_a, enc_b],
    "compared": min(len(a), len(b)),
    "differ": differ[:10],
    "n_differ": len(differ),
    "decode_seconds": [time_a, time_b],
}))
