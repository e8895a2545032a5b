"""Regenerate the PIVlab MAT 7.3 "all frames" fixture (spec piv.md 2.6, A5): python3 make_mat73_cells.py
(needs h5py; the tests read the committed file with hdf5-pure, no Python).

pivlab-v73-cells.mat mimics what MATLAB's `save -v7.3` writes for PIVlab's all-frames export:
a 512-byte userblock with MATLAB's header text, every variable a {3 x 1} cell array (an HDF5
dataset of object references, shape (1, 3), MATLAB_class "cell") whose elements are datasets
in the `#refs#` group with MATLAB_class "double", stored transposed ([ny x nx] in MATLAB =
HDF5 (nx, ny)); u_smoothed / v_smoothed are cells of empty arrays (MATLAB_empty, the data its
dims), so the reader must pick the filtered stage; calxy, calu, calv plain 1 x 1 doubles,
units a char array.
Grid: x = 4:3:16 (nx = 5), y = 4:3:13 (ny = 4). Frame f = 0, 1, 2:
  u_filtered = 0.01 x + 0.001 y + f + 0.5, v_filtered = -0.02 x + 0.1 f,
  typevector_filtered 1, with 0 (masked) at MATLAB (row f, col f + 1) and 2 at (row 3, col f);
  u_original = u_filtered - 0.5 (NaN where masked), v_original = v_filtered (NaN where masked).
"""
import h5py
import numpy as np

FRAMES = 3
x, y = np.meshgrid(np.arange(4.0, 17.0, 3.0), np.arange(4.0, 14.0, 3.0))  # [ny x nx]


def frame(f):
    tv = np.ones_like(x)
    tv[f, f + 1] = 0
    tv[3, f] = 2
    u = 0.01 * x + 0.001 * y + f + 0.5
    v = -0.02 * x + 0.1 * f
    masked = tv == 0
    return dict(x=x, y=y, u_filtered=u, v_filtered=v, typevector_filtered=tv,
                u_original=np.where(masked, np.nan, u - 0.5), v_original=np.where(masked, np.nan, v),
                typevector_original=tv, u_smoothed=None, v_smoothed=None)


frames = [frame(f) for f in range(FRAMES)]
header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Dec 14 03:30:00 2026 HDF5 schema 1.00 ."
with h5py.File("pivlab-v73-cells.mat", "w", userblock_size=512, libver="earliest") as h:
    refs = h.create_group("#refs#")
    count = 0

    def element(a):
        global count
        # MATLAB's own names: a, b, ..., z, ba, bb, ...
        n, name = count, ""
        while True:
            n, r = divmod(n, 26)
            name = chr(ord("a") + r) + name
            if n == 0:
                break
        count += 1
        if a is None:
            d = refs.create_dataset(name, data=np.array([0, 0], dtype=np.uint64))
            d.attrs["MATLAB_empty"] = np.uint8(1)
        else:
            d = refs.create_dataset(name, data=a.T)
        d.attrs["MATLAB_class"] = np.bytes_("double")
        return d.ref

    for var in frames[0]:
        cell = np.array([[element(fr[var]) for fr in frames]], dtype=h5py.ref_dtype)
        d = h.create_dataset(var, data=cell)
        d.attrs["MATLAB_class"] = np.bytes_("cell")
    for var in ("calxy", "calu", "calv"):
        d = h.create_dataset(var, data=np.ones((1, 1)))
        d.attrs["MATLAB_class"] = np.bytes_("double")
    units = np.frombuffer("[px] respectively [px/frame]".encode("utf-16-le"), dtype=np.uint16)
    d = h.create_dataset("units", data=units.reshape(-1, 1))
    d.attrs["MATLAB_class"] = np.bytes_("char")
    d.attrs["MATLAB_int_decode"] = np.int32(2)
with open("pivlab-v73-cells.mat", "r+b") as out:
    out.write(header.ljust(116, b" ") + bytes(8) + b"\x00\x02" + b"IM")
