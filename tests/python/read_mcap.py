"""Reads an undulate MCAP recording with Python's `mcap` package and prints a JSON report:
message counts per topic, the field names of each topic's messages, encodings, chunk
compression, the /loads cl values and the number of null values per topic (the recording
contract forbids them in JSON). The data topics are read in either message encoding, as a user
without the `undulate` package would: protobuf (the default) through mcap-protobuf-support's
decoder, JSON with json.loads. The Foxglove scene beside them is tests/python/read_foxglove.py's."""
import json
import sys
from collections import Counter

from mcap.decoder import DecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory


class JsonDecoderFactory(DecoderFactory):
    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


def walk(value):
    """Every scalar of a JSON value."""
    if isinstance(value, dict):
        for v in value.values():
            yield from walk(v)
    elif isinstance(value, list):
        for v in value:
            yield from walk(v)
    else:
        yield value


def field_names(body):
    """A decoded message's field names: a JSON object's keys, a protobuf message's fields."""
    if isinstance(body, dict):
        return sorted(body)
    return sorted(f.name for f in body.DESCRIPTOR.fields)


def value(body, name):
    return body[name] if isinstance(body, dict) else getattr(body, name)


with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[JsonDecoderFactory(), ProtobufDecoderFactory()])
    summary = reader.get_summary()
    scene = {c.id for c in summary.channels.values() if c.topic.startswith("/scene/")}
    counts, cl, fields, nulls = Counter(), [], {}, Counter()
    schema_enc, msg_enc = set(), set()
    for schema, channel, message, body in reader.iter_decoded_messages():
        if channel.id in scene:
            continue
        counts[channel.topic] += 1
        schema_enc.add(schema.encoding)
        msg_enc.add(channel.message_encoding)
        assert value(body, "step") >= 1 and message.log_time == round(value(body, "t") * 1e9)
        fields.setdefault(channel.topic, field_names(body))
        if isinstance(body, dict):
            nulls[channel.topic] += sum(v is None for v in walk(body))
        if channel.topic == "/loads":
            cl.append(value(body, "cl"))
    compression = {c.compression for c in summary.chunk_indexes}
    print(json.dumps({
        "counts": counts,
        "schema_encoding": schema_enc.pop(),
        "message_encoding": msg_enc.pop(),
        "compression": compression.pop(),
        "cl": cl,
        "fields": fields,
        "nulls": nulls,
    }))
