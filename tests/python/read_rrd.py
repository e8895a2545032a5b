"""Reads a .rrd written by undulate with rerun-sdk's RrdReader and prints a JSON report: per
entity the number of rows and the steps logged, the coefficients/cl values in step order, and
a digest of each entity's data (row ids and wall-clock log_time left out, so a live run, a
streamed copy and a replay can be compared)."""
import hashlib
import json
import sys
from collections import defaultdict

import rerun as rr

rows = defaultdict(list)
for chunk in rr.experimental.RrdReader(sys.argv[1]).stream():
    batch = chunk.to_record_batch()
    names = [n for n in batch.schema.names if n not in ("rerun.controls.RowId", "log_time")]
    if "step" not in names:
        continue
    columns = {n: batch.column(batch.schema.names.index(n)).to_pylist() for n in names}
    for i in range(batch.num_rows):
        rows[str(chunk.entity_path)].append({n: columns[n][i] for n in names})

report = {"entities": {}, "digest": {}, "cl": []}
for path, entity_rows in rows.items():
    entity_rows.sort(key=lambda r: r["step"])
    report["entities"][path] = {
        "rows": len(entity_rows),
        "steps": [r["step"] for r in entity_rows],
    }
    text = json.dumps(entity_rows, sort_keys=True, default=str)
    report["digest"][path] = hashlib.sha256(text.encode()).hexdigest()
    if path == "/coefficients/cl":
        report["cl"] = [r["Scalars:scalars"][0] for r in entity_rows]
print(json.dumps(report))
