"""Reads a .rrd written by undulate with rerun-sdk's RrdReader and prints a JSON report: per
entity the number of rows and the steps logged, the coefficients/cl and coefficients/cd values
in step order, and
a digest of each entity's data (row ids and wall-clock log_time left out, so a live run, a
streamed copy and a replay can be compared). Entity paths given after the file also have their
columns at their last step reported whole (its rows merged), under "last". Under "views",
the views of the last blueprint in the file (the one active at the end): name, class and the
y-axis range of time series where the blueprint sets one; "blueprints" counts them."""
import hashlib
import json
import sys
from collections import defaultdict

import pyarrow as pa
import rerun as rr


def values(column):
    """Python values of a column; durations (sim_time) as integer nanoseconds, which
    datetime.timedelta cannot hold."""
    if pa.types.is_duration(column.type):
        column = column.cast(pa.int64())
    return column.to_pylist()


rows = defaultdict(list)
for chunk in rr.experimental.RrdReader(sys.argv[1]).stream():
    batch = chunk.to_record_batch()
    names = [n for n in batch.schema.names if n not in ("rerun.controls.RowId", "log_time")]
    if "step" not in names:
        continue
    columns = {n: values(batch.column(batch.schema.names.index(n))) for n in names}
    for i in range(batch.num_rows):
        rows[str(chunk.entity_path)].append({n: columns[n][i] for n in names})

report = {"entities": {}, "digest": {}, "cl": [], "cd": [], "last": {}}


def blueprint_views(reader, store):
    """Name, class and y range of every view of a blueprint store, by view path."""
    views = defaultdict(dict)
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        path = str(chunk.entity_path)
        for name in batch.schema.names:
            value = batch.column(batch.schema.names.index(name)).to_pylist()[-1]
            if name == "ViewBlueprint:display_name":
                views[path]["name"] = value[0]
            elif name == "ViewBlueprint:class_identifier":
                views[path]["class"] = value[0]
            elif name == "ScalarAxis:range" and path.endswith("/ScalarAxis"):
                views[path[: -len("/ScalarAxis")]]["range"] = value[0]
    return sorted(views.values(), key=lambda v: v.get("name", ""))


reader = rr.experimental.RrdReader(sys.argv[1])
blueprints = reader.blueprints()
report["blueprints"] = len(blueprints)
# RrdReader lists the blueprint stores in no set order: the one active at the end is the
# run's last, which sets the time series' y ranges (the first one sets none).
views = [blueprint_views(reader, b) for b in blueprints]
report["views"] = max(views, key=lambda v: sum("range" in w for w in v), default=[])
for path, entity_rows in rows.items():
    entity_rows.sort(key=lambda r: r["step"])
    report["entities"][path] = {
        "rows": len(entity_rows),
        "steps": [r["step"] for r in entity_rows],
    }
    text = json.dumps(entity_rows, sort_keys=True, default=str)
    report["digest"][path] = hashlib.sha256(text.encode()).hexdigest()
    for name in ("cl", "cd"):
        if path == f"/coefficients/{name}":
            report[name] = [r["Scalars:scalars"][0] for r in entity_rows]
    if path in sys.argv[2:]:
        last = {}
        for r in entity_rows:
            if r["step"] == entity_rows[-1]["step"]:
                last.update({k: v for k, v in r.items() if v is not None})
        report["last"][path] = last
print(json.dumps(report))
