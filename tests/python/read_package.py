"""Reads recordings with the `undulate` Python package and compares every number with the
Rust side: every topic as an xarray Dataset against the messages the Rust reader decoded
(NAME.json: topic -> list of messages), the /loads DataFrame and long table against
`undulate export` (NAME.loads.csv, NAME.dp.csv), the case dict against the metadata record.
Equality is exact (f64 ==). Prints a JSON report: values compared, mismatches.

Usage: read_package.py DIR NAME...  (DIR/NAME.mcap and the files above)"""
import csv
import json
import sys

import numpy as np

import undulate

directory, names = sys.argv[1], sys.argv[2:]
compared, mismatches, topics = 0, [], {}


def check(ok, what):
    """Counts one comparison; keeps the first mismatches."""
    global compared
    compared += 1
    if not ok and len(mismatches) < 20:
        mismatches.append(what)


def same_table(frame, path, what):
    """A pandas DataFrame against a CSV file of `undulate export`, cell by cell as f64."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    check(rows[0] == list(frame.columns), f"{what}: columns {rows[0]} != {list(frame.columns)}")
    check(len(rows) - 1 == len(frame), f"{what}: {len(rows) - 1} rows != {len(frame)}")
    for row, values in zip(rows[1:], frame.itertuples(index=False)):
        check([float(c) for c in row] == [float(v) for v in values], f"{what}: {row} != {values}")


for name in names:
    rec = undulate.open(f"{directory}/{name}.mcap")
    with open(f"{directory}/{name}.json") as f:
        reference = json.load(f)
    check(rec.topics == sorted(reference), f"{name}: topics {rec.topics} != {sorted(reference)}")
    for topic, messages in reference.items():
        ds = rec.dataset(topic)
        topics.setdefault(topic, 0)
        topics[topic] += 1
        # Every field of any message: one the encoding leaves out while it is zero is in some
        # messages only (/loads.drag_moment before the boundary layer starts).
        absent = {}
        for m in messages:
            for k, v in m.items():
                absent.setdefault(k, [] if isinstance(v, list) else 0)
        fields = set(absent)
        check(set(ds.variables) == fields, f"{name} {topic}: {sorted(ds.variables)} != {sorted(fields)}")
        for field in fields & set(ds.variables):
            values = ds[field].values
            for i, m in enumerate(messages):
                want = m.get(field, absent[field])
                if ds[field].dims == ("t",):
                    got = values[i].item()
                elif ds[field].ndim == 1:  # a station coordinate, the same every step
                    got = values.tolist()
                else:
                    row = values[i]
                    check(bool(np.isnan(row[len(want):]).all()), f"{name} {topic}.{field}: padding")
                    got = row[: len(want)].tolist()
                check(got == want, f"{name} {topic}.{field} message {i}: {got} != {want}")
    same_table(rec.dataframe("/loads"), f"{directory}/{name}.loads.csv", f"{name} /loads")
    same_table(rec.long("/loads", ["sc", "dp"]), f"{directory}/{name}.dp.csv", f"{name} /loads sc,dp")
    meta = rec.metadata["case"]
    check(rec.case["name"] == name, f"{name}: case name {rec.case['name']}")
    check(rec.case["time"]["dt"] == float(meta["dt"]), f"{name}: dt {rec.case['time']}")
    check(rec.case["time"]["steps"] == int(meta["steps"]), f"{name}: steps {rec.case['time']}")

print(json.dumps({"compared": compared, "mismatches": mismatches, "topics": topics}))
