"""Regenerate the PIVlab MAT v5 fixtures (spec piv.md 2.6, A5): python3 make_mat_fixtures.py.

pivlab-v5.mat       compressed, single frame, u_smoothed set (reader must pick smoothed)
pivlab-v5-raw.mat   uncompressed, single frame, u_smoothed empty (reader must pick filtered)
pivlab-v5-cells.mat compressed, all-frames export: {2 x 1} cell arrays (reader must refuse)
Grid: x = 4:3:31 (nx = 10), y = 4:3:25 (ny = 8), MATLAB [ny x nx]; typevector 0 at (row 2, col 3),
2 at (row 5, col 7); u = 0.01 x + 0.001 y (+0.5 filtered, +1 smoothed), v = -0.02 x.
"""
import numpy as np
from scipy.io import savemat

x, y = np.meshgrid(np.arange(4.0, 32.0, 3.0), np.arange(4.0, 26.0, 3.0))
tv = np.ones_like(x)
tv[2, 3] = 0
tv[5, 7] = 2
u = 0.01 * x + 0.001 * y
v = -0.02 * x
u0 = np.where(tv == 0, np.nan, u)
v0 = np.where(tv == 0, np.nan, v)
common = dict(x=x, y=y, u_original=u0, v_original=v0, typevector_original=tv,
              u_filtered=u0 + 0.5, v_filtered=v0, typevector_filtered=tv,
              calxy=1.0, calu=1.0, calv=1.0, units="[px] respectively [px/frame]",
              information="typevector: 0 masked, 1 regular, 2 filtered")
savemat("pivlab-v5.mat", dict(common, u_smoothed=u0 + 1.0, v_smoothed=v0),
        do_compression=True)
savemat("pivlab-v5-raw.mat", dict(common, u_smoothed=np.zeros((0, 0)), v_smoothed=np.zeros((0, 0))),
        do_compression=False)

def cells(a):
    c = np.empty((2, 1), dtype=object)
    c[0, 0], c[1, 0] = a, a
    return c

savemat("pivlab-v5-cells.mat",
        {k: (cells(val) if isinstance(val, np.ndarray) else val) for k, val in common.items()},
        do_compression=True)
