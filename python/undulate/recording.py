"""An undulate recording opened with the official `mcap` reader, decoded once and kept as
per-topic lists of messages; views as NumPy, pandas and xarray on top."""

import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
from mcap.reader import make_reader

from .decode import FACTORIES

# The station coordinate of an array, by preference: arc length of nodes, of collocation points.
_STATIONS = ("s", "sc")


def _omitted_when_zero(channel) -> list[str]:
    """The fields a protobuf channel's messages hold that the JSON encoding leaves out when zero
    or empty (its `omitted_when_zero` metadata): dropped when zero, so that either encoding
    gives the same fields (a 2D message, for one, has none of the 3D fields)."""
    listed = channel.metadata.get("omitted_when_zero", "")
    return listed.split(",") if listed else []


def _fields(messages: list[dict]) -> dict:
    """Every field of a topic's messages, in order of first appearance, with the value a
    message that lacks it stands for: a field the encoding leaves out while it is zero
    (`/loads.drag_moment` before the boundary layer starts) is in some messages only."""
    fields = {}
    for m in messages:
        for name, value in m.items():
            fields.setdefault(name, [] if isinstance(value, list) else 0)
    return fields


def open(path) -> "Recording":
    """Reads the recording at `path` (every message decoded, CRCs checked)."""
    return Recording(path)


class Recording:
    """Every message of an undulate recording's data topics, by topic, and its metadata
    records (the Foxglove scene topics, `foxglove.*` schemas, are for Foxglove and left out)."""

    def __init__(self, path):
        self.path = Path(path)
        self._messages: dict[str, list[dict]] = {}
        with self.path.open("rb") as f:
            reader = make_reader(f, validate_crcs=True, decoder_factories=FACTORIES)
            for schema, channel, _, decoded in reader.iter_decoded_messages(log_time_order=False):
                if schema is not None and schema.name.startswith("foxglove."):
                    continue
                for name in _omitted_when_zero(channel):
                    if decoded.get(name, 0) in (0, []):
                        decoded.pop(name, None)
                self._messages.setdefault(channel.topic, []).append(decoded)
            self.metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for messages in self._messages.values():
            messages.sort(key=lambda m: m["step"])

    @property
    def topics(self) -> list[str]:
        """The topics that hold messages, sorted."""
        return sorted(self._messages)

    @property
    def case(self) -> dict:
        """The resolved case (the `case` metadata record's TOML) as a dict."""
        return tomllib.loads(self.metadata["case"]["toml"])

    def messages(self, topic: str) -> list[dict]:
        """The decoded messages of `topic` in step order."""
        if topic not in self._messages:
            raise KeyError(f"no messages on topic {topic} (topics: {', '.join(self.topics)})")
        return self._messages[topic]

    def arrays(self, topic: str) -> dict:
        """Each field of `topic` as NumPy: a scalar field one value per message; an array field
        a 2-D array (message by element), or a list of 1-D arrays when its length varies."""
        messages = self.messages(topic)
        out = {}
        for name, absent in _fields(messages).items():
            values = [m.get(name, absent) for m in messages]
            if isinstance(absent, list):
                rows = [np.asarray(v, dtype=float) for v in values]
                same = len({len(r) for r in rows}) == 1
                out[name] = np.stack(rows) if same else rows
            else:
                out[name] = np.asarray(values)
        return out

    def dataframe(self, topic: str) -> pd.DataFrame:
        """The scalar fields of `topic`, one row per recorded step (step and t first)."""
        messages = self.messages(topic)
        fields = _fields(messages)
        names = [k for k, v in fields.items() if not isinstance(v, list)]
        names.sort(key=lambda c: (c != "step", c != "t", c))
        return pd.DataFrame({c: [m.get(c, fields[c]) for m in messages] for c in names})

    def long(self, topic: str, fields=None) -> pd.DataFrame:
        """Array fields of `topic` in long format: one row per element, columns step, t,
        index, then each field (every array field of one length when `fields` is None)."""
        messages = self.messages(topic)
        first = messages[0]
        if fields is None:
            arrays = [k for k, v in first.items() if isinstance(v, list)]
            fields = [k for k in arrays if len(first[k]) == len(first[arrays[0]])]
        rows = {"step": [], "t": [], "index": []}
        rows.update({f: [] for f in fields})
        for m in messages:
            n = len(m[fields[0]])
            if any(len(m[f]) != n for f in fields):
                raise ValueError(f"{topic}: fields {fields} differ in length at step {m['step']}")
            rows["step"] += [m["step"]] * n
            rows["t"] += [m["t"]] * n
            rows["index"] += range(n)
            for f in fields:
                rows[f] += m[f]
        return pd.DataFrame(rows)

    def dataset(self, topic: str) -> xr.Dataset:
        """`topic` as an xarray Dataset over time `t` (with `step` beside it): scalars along t,
        arrays time by station. Arrays of one length share a dimension, named after the
        topic's arc-length field of that length (`s` nodes, `sc` collocation points), its
        values the coordinate when they do not change; arrays with no such field share
        `index` (the wake's vortices, oldest first), padded with NaN where the length varies
        (`index_<width>` when several widths: a 3D wake's nodes and rings)."""
        fields = self.arrays(topic)
        coords = {"t": fields["t"], "step": ("t", fields["step"])}
        groups = {}
        width = lambda rows: max((len(v) for v in rows), default=0)  # noqa: E731
        for name, value in fields.items():
            if isinstance(value, list):
                groups.setdefault(width(value), []).append(name)
            elif value.ndim == 2:
                groups.setdefault(value.shape[1], []).append(name)
        dims, unnamed = {}, [k for k, names in groups.items() if not set(names) & set(_STATIONS)]
        for key, names in groups.items():
            arc = next((s for s in _STATIONS if s in names), None)
            if arc is None:
                dims[key] = "index" if len(unnamed) == 1 else f"index_{key or 'varying'}"
            elif (fields[arc] == fields[arc][0]).all():
                dims[key] = arc
                coords[arc] = fields[arc][0]
            else:
                dims[key] = f"{arc}_index"
        data = {}
        for name, value in fields.items():
            if name in coords:
                continue
            if isinstance(value, list):
                padded = np.full((len(value), width(value)), np.nan)
                for row, v in zip(padded, value):
                    row[: len(v)] = v
                data[name] = (("t", dims[width(value)]), padded)
            elif value.ndim == 2:
                data[name] = (("t", dims[value.shape[1]]), value)
            else:
                data[name] = ("t", value)
        return xr.Dataset(data, coords=coords, attrs={"topic": topic})
