//! HDF5 files through `hdf5-pure` (feature `hdf5`): PIVlab MAT 7.3 exports (single-frame
//! arrays, all-frames cell arrays) and pivpy netCDF-4 (spec piv.md 2.6, 2.8).

use super::Input;
use super::grid::build;
use super::table::{Layout, Rows};
use crate::piv::error::PivError;
use crate::piv::field::PivField;

/// A dataset as (shape, row-major values), if present.
fn dataset(file: &hdf5_pure::File, name: &str) -> Option<(Vec<u64>, Vec<f64>)> {
    let ds = file.dataset(name).ok()?;
    Some((ds.shape().ok()?, ds.read_f64().ok()?))
}

/// Whether MATLAB marks a v7.3 array empty (its data are then its dimensions).
fn matlab_empty(ds: &hdf5_pure::Dataset) -> bool {
    ds.attrs().is_ok_and(|a| a.contains_key("MATLAB_empty"))
}

/// The number of cells of MAT 7.3 variable `name` if it is a cell array: a dataset of object
/// references into `#refs#`, one per cell (PIVlab's all-frames export, spec piv.md 2.6).
fn cells(file: &hdf5_pure::File, name: &str) -> Option<usize> {
    Some(file.dataset(name).ok()?.dereference().ok()?.len())
}

/// The values of MAT 7.3 variable `name` (MATLAB's arrays transposed, element order
/// irrelevant to the grid builder): cell `k` of a cell array, else the array itself; None
/// if absent or empty.
fn mat_variable(file: &hdf5_pure::File, name: &str, k: usize) -> Option<Vec<f64>> {
    let ds = file.dataset(name).ok()?;
    let ds = match ds.dereference() {
        Ok(cells) => match cells.into_iter().nth(k)? {
            hdf5_pure::Object::Dataset(d) => *d,
            _ => return None,
        },
        Err(_) => ds,
    };
    (!matlab_empty(&ds)).then(|| ds.read_f64().ok()).flatten()
}

/// Read a MAT 7.3 (`x`, `y`, `u_*`, `typevector_*` as arrays or as PIVlab's all-frames
/// cell arrays, or pivpy's `x_N`, `u_N`) or netCDF-4 (`grid_n`, `grid_z`, `velocity_n/z`,
/// `chc`) HDF5 file (spec piv.md 2.6, 2.8); `--piv-frame` picks the frame (the cell, the
/// `_N`, the netCDF `t`).
pub fn read(input: &Input) -> Result<PivField, PivError> {
    let file = hdf5_pure::File::from_bytes(input.bytes.clone())
        .map_err(|e| input.err(format!("HDF5: {e}")))?;
    // pivpy's netCDF `chc` carries OpenPIV's flags (1 = invalid: its 715 ones are interTest's
    // flags == 1); PIVlab's typevector 0 = masked.
    let netcdf = file.dataset("velocity_n").is_ok();
    let flag_title = if netcdf { "flags" } else { "typevector" };
    let titles: Vec<String> = ["x", "y", "u", "v", flag_title].map(String::from).to_vec();
    let layout = Layout::from_titles(&titles, &input.name, 0)?;
    let mut rows = Rows::new(&layout);
    let k = input.opts.frame.unwrap_or(0);
    let mut push =
        |vals: [f64; 5]| rows.push(&layout, &vals, input.opts.keep_interpolated, &input.name, 0);
    // A cell array's frame: (index, frames in the file).
    let mut frame = None;
    let format = if let (Some(gx), Some(gy), Some((shape, u)), Some((_, v))) = (
        dataset(&file, "grid_n"),
        dataset(&file, "grid_z"),
        dataset(&file, "velocity_n"),
        dataset(&file, "velocity_z"),
    ) {
        // netCDF-4 written by pivpy: (t, x, y) (spec piv.md 2.8).
        let (nx, ny) = (gx.1.len(), gy.1.len());
        let nt = shape.first().copied().unwrap_or(1) as usize;
        frame = Some((k, nt));
        if k >= nt || u.len() != nt * nx * ny {
            return Err(input.err(format!(
                "frame {k} not in the file ({nt} frames of {nx}x{ny})"
            )));
        }
        let chc = dataset(&file, "chc").map(|c| c.1);
        let xy_order = shape.get(1).copied() == Some(nx as u64);
        for ix in 0..nx {
            for iy in 0..ny {
                let at = k * nx * ny + if xy_order { ix * ny + iy } else { iy * nx + ix };
                let flag = chc.as_ref().map_or(0.0, |c| c[at]);
                push([gx.1[ix], gy.1[iy], u[at], v[at], flag])?;
            }
        }
        "netcdf4"
    } else {
        // MAT 7.3: PIVlab's all-frames export holds {nframes x 1} cell arrays, one frame a
        // cell; pivpy's writes `x_K`, `u_K`, ... per frame.
        let frames = cells(&file, "x");
        if let Some(n) = frames
            && k >= n
        {
            return Err(input.err(format!(
                "--piv-frame {k}: the file holds {n} frames (0 to {})",
                n - 1
            )));
        }
        let suffix = [String::new(), format!("_{k}")];
        let find = |base: &str| {
            suffix
                .iter()
                .find_map(|s| mat_variable(&file, &format!("{base}{s}"), k))
        };
        let stage = ["u_smoothed", "u_filtered", "u_original", "u"]
            .into_iter()
            .find_map(|s| Some((s, find(s)?, find(&s.replacen('u', "v", 1))?)));
        let (Some(x), Some(y), Some((name, u, v))) = (find("x"), find("y"), stage) else {
            return Err(input.err("no x, y, u, v datasets"));
        };
        let tv = find(
            &name
                .replacen('u', "typevector", 1)
                .replace("smoothed", "filtered"),
        );
        let n = x.len();
        if [&y, &u, &v].iter().any(|a| a.len() != n) || tv.as_ref().is_some_and(|t| t.len() != n) {
            return Err(input.err("x, y, u, v, typevector differ in size"));
        }
        for i in 0..n {
            let t = tv.as_ref().map_or(1.0, |t| t[i]);
            push([x[i], y[i], u[i], v[i], t])?;
        }
        if let Some(n) = frames {
            frame = Some((k, n));
        }
        "mat73"
    };
    let mut meta = input.meta(Vec::new());
    meta.source.aux.insert("container".into(), format.into());
    if let Some((k, n)) = frame {
        meta.source.frame = Some(k as u64);
        meta.source.aux.insert("frames".into(), n.to_string());
    }
    if format == "mat73" {
        meta.y_down = input.opts.y_down.unwrap_or(true);
    }
    input.set_units(&mut meta, "px", "px/frame")?;
    build(rows, meta)
}
