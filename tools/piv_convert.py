#!/usr/bin/env python3
"""Convert LaVision DaVis binary vector fields (.vc7) to undulate's canonical PIV text format.

Spec: piv.md 2.5 (decoding rules) and 5.2 (canonical format).  Needs `pip install lvpyio`
(LaVision's reader, "Free To Use But Restricted" licence: never vendored).  lvpyio's own
`as_masked_array()` fails with numpy >= 2.4, so the choice/sign rules are applied here by hand:

* per vector take U{c}, V{c} with c = ACTIVE_CHOICE (0-3); choices 4, 5 (filled / smoothed)
  use the last choice slot;
* valid = MASK & ENABLED (a missing component means all ones);
* value = scales.i.offset + raw * scales.i.slope, times sign(scales.x.slope) for u and
  sign(scales.y.slope) for v;
* x = scales.x.offset + (ix + 0.5) * grid.x * scales.x.slope (same for y);
* mm -> m; FrameDt -> pulse_dt_s; AcqTimeSeries -> time_s.

Usage:  python3 tools/piv_convert.py B00001.VC7 -o B00001.txt [--frame 0] [--plane 0]
Output: `# undulate-piv 1` header, then `x y u v flags mask choice` (tab separated, %.9e),
readable by `undulate piv inspect` (format `canonical`) and by OpenPIV users.
"""
import argparse
import re
import sys

import numpy as np

UNIT_TO_M = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6}
PER_S = {"s": 1.0, "ms": 1e3, "us": 1e6, "µs": 1e6, "ns": 1e9}


def seconds(text):
    """'40 us' or '1529976 µs' -> seconds (None if absent or unparsable)."""
    m = re.match(r"\s*([-+0-9.eE]+)\s*(\S+)", str(text or ""))
    if not m or m.group(2) not in PER_S:
        return None
    return float(m.group(1)) / PER_S[m.group(2)]


def plane(frame, name, p, default):
    comp = frame.components.get(name) if hasattr(frame.components, "get") else None
    if comp is None:
        return np.full(frame.shape, default)
    return np.asarray(comp.planes[p] if hasattr(comp, "planes") else comp[p])


def decode(frame, p):
    """u, v (scaled, signed), valid, choice for plane p (spec piv.md 2.5)."""
    choice = plane(frame, "ACTIVE_CHOICE", p, 0).astype(int)
    last = frame.choices - 1
    u = np.zeros(frame.shape)
    v = np.zeros(frame.shape)
    for c in range(frame.choices):
        pick = (choice == c) | ((c == last) & np.isin(choice, (4, 5)))
        u[pick] = plane(frame, f"U{c}", p, 0.0)[pick]
        v[pick] = plane(frame, f"V{c}", p, 0.0)[pick]
    si = frame.scales.i
    u = (si.offset + u * si.slope) * np.sign(frame.scales.x.slope)
    v = (si.offset + v * si.slope) * np.sign(frame.scales.y.slope)
    mask = plane(frame, "MASK", p, 1).astype(bool)
    enabled = plane(frame, "ENABLED", p, 1).astype(bool)
    return u, v, mask, enabled, choice


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("input")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--frame", type=int, default=0, help="frame index in the buffer")
    ap.add_argument("--plane", type=int, default=0)
    a = ap.parse_args()
    import lvpyio  # imported late so that --help works without it

    frame = lvpyio.read_buffer(a.input)[a.frame]
    sx, sy = frame.scales.x, frame.scales.y
    if sx.unit not in UNIT_TO_M or frame.scales.i.unit != "m/s":
        sys.exit(f"{a.input}: units {sx.unit!r}, {frame.scales.i.unit!r}: only length and m/s supported")
    k = UNIT_TO_M[sx.unit]
    u, v, mask, enabled, choice = decode(frame, a.plane)
    ny, nx = frame.shape
    x = (sx.offset + (np.arange(nx) + 0.5) * frame.grid.x * sx.slope) * k
    y = (sy.offset + (np.arange(ny) + 0.5) * frame.grid.y * sy.slope) * k
    valid = mask & enabled
    attrs = frame.attributes
    with open(a.out, "w") as f:
        f.write("# undulate-piv 1\n# length_unit m\n# velocity_unit m/s\n# y_axis up\n")
        f.write(f"# source {a.input} (lvpyio {getattr(lvpyio, '__version__', '?')}, plane {a.plane})\n")
        for key, val in (("pulse_dt_s", seconds(attrs.get("FrameDt"))),
                         ("time_s", seconds(attrs.get("AcqTimeSeries"))),
                         ("frame", a.frame)):
            if val is not None:
                f.write(f"# {key} {val!r}\n")
        f.write("# x\ty\tu\tv\tflags\tmask\tchoice\n")
        for iy in range(ny):
            for ix in range(nx):
                ok = valid[iy, ix]
                cells = (x[ix], y[iy], u[iy, ix], v[iy, ix])
                f.write("\t".join(f"{c:.9e}" for c in cells))
                f.write(f"\t{0 if ok else 1}\t{0 if mask[iy, ix] else 1}\t{choice[iy, ix]}\n")
    vv = v[valid]
    print(f"{a.input}: {nx}x{ny}, {valid.sum()} valid, mean V = {vv.mean():.6g} m/s, "
          f"U in [{u[valid].min():.5g}, {u[valid].max():.5g}] m/s, "
          f"x in [{x[0] / k:.6g}, {x[-1] / k:.6g}] {sx.unit}, y in [{y[0] / k:.6g}, {y[-1] / k:.6g}] {sx.unit}, "
          f"choices {dict((int(c), int(n)) for c, n in zip(*np.unique(choice[valid], return_counts=True)))}", file=sys.stderr)


if __name__ == "__main__":
    main()
