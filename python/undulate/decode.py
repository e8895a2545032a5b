"""Message decoders for the official `mcap` reader, chosen by each channel's message encoding:
protobuf (the default of `undulate run`, through `mcap-protobuf-support`) and JSON
(`--encoding json`). Every decoder gives a dict of field name to value
(a number, bool, string, or a list for an array field)."""

import json
from typing import Any, Callable, Optional

from mcap.decoder import DecoderFactory
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory as Protobuf


class JsonDecoderFactory(DecoderFactory):
    """Decodes `json` messages with json.loads (exact for the f64 values undulate writes)."""

    def decoder_for(
        self, message_encoding: str, schema: Optional[Schema]
    ) -> Optional[Callable[[bytes], Any]]:
        if message_encoding != "json":
            return None
        return json.loads


def _proto_fields(message) -> dict:
    """A protobuf message as a dict of every field (zeros included, repeated as lists)."""
    out = {}
    for field in message.DESCRIPTOR.fields:
        value = getattr(message, field.name)
        is_repeated = getattr(field, "is_repeated", None)
        repeated = is_repeated if is_repeated is not None else field.label == field.LABEL_REPEATED
        out[field.name] = list(value) if repeated else value
    return out


class ProtobufDecoderFactory(DecoderFactory):
    """Decodes `protobuf` messages with mcap-protobuf-support's decoder factory, into dicts."""

    def decoder_for(
        self, message_encoding: str, schema: Optional[Schema]
    ) -> Optional[Callable[[bytes], Any]]:
        if message_encoding != "protobuf":
            return None
        decode = Protobuf().decoder_for(message_encoding, schema)
        if decode is None:
            return None
        return lambda data: _proto_fields(decode(data))


FACTORIES = [JsonDecoderFactory(), ProtobufDecoderFactory()]
"""The decoder factories handed to mcap's reader, one per message encoding."""
