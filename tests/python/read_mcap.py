"""Reads an undulate MCAP recording with Python's `mcap` package and prints a JSON report:
message counts per topic, the field names of each topic's messages, encodings, chunk
compression, the /loads cl values and the number of null values per topic (the recording
contract forbids them). Only the data topics (JSON) are read: the Foxglove scene beside them
is tests/python/read_foxglove.py's."""
import json
import sys
from collections import Counter

from mcap.reader import make_reader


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


with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    counts, cl, fields, nulls = Counter(), [], {}, Counter()
    schema_enc, msg_enc = set(), set()
    for schema, channel, message in reader.iter_messages():
        if channel.message_encoding != "json":
            continue
        counts[channel.topic] += 1
        schema_enc.add(schema.encoding)
        msg_enc.add(channel.message_encoding)
        body = json.loads(message.data)
        assert body["step"] >= 1 and message.log_time == round(body["t"] * 1e9)
        fields.setdefault(channel.topic, sorted(body))
        nulls[channel.topic] += sum(v is None for v in walk(body))
        if channel.topic == "/loads":
            cl.append(body["cl"])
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
