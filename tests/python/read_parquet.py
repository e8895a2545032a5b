"""Reads `undulate export --format parquet` tables with pandas (pyarrow) beside the CSV
export of the same selections; prints, per table, the column types and whether every cell
equals the CSV's (floats parsed round-trip, so equal means the same f64)."""

import json
import sys
from pathlib import Path

import pandas as pd

parquet_dir, csv_dir = Path(sys.argv[1]), Path(sys.argv[2])
out = {}
for p in sorted(parquet_dir.glob("*.parquet")):
    pq = pd.read_parquet(p)
    cv = pd.read_csv(csv_dir / (p.stem + ".csv"), float_precision="round_trip",
                     keep_default_na=False)
    same = list(pq.columns) == list(cv.columns) and len(pq) == len(cv)
    for c in pq.columns if same else []:
        a, b = pq[c], cv[c]
        if a.dtype == bool:
            b = b.astype(int).astype(bool)
        same = same and bool((a.to_numpy() == b.to_numpy()).all())
    out[p.stem] = {
        "rows": len(pq),
        "dtypes": {c: str(t) for c, t in pq.dtypes.items()},
        "same": same,
    }
print(json.dumps(out))
