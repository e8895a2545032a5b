//! HDF5 files through `hdf5-pure` (feature `hdf5`): PIVlab MAT 7.3 numeric exports and pivpy
//! netCDF-4 (spec piv.md 2.6, 2.8).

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

/// Read a MAT 7.3 (`x`, `y`, `u_*`, `typevector_*` or pivpy's `x_N`, `u_N`) or netCDF-4
/// (`grid_n`, `grid_z`, `velocity_n/z`, `chc`) HDF5 file (spec piv.md 2.6, 2.8).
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
    let format = if let (Some(gx), Some(gy), Some((shape, u)), Some((_, v))) = (
        dataset(&file, "grid_n"),
        dataset(&file, "grid_z"),
        dataset(&file, "velocity_n"),
        dataset(&file, "velocity_z"),
    ) {
        // netCDF-4 written by pivpy: (t, x, y) (spec piv.md 2.8).
        let (nx, ny) = (gx.1.len(), gy.1.len());
        let nt = shape.first().copied().unwrap_or(1) as usize;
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
        // MAT 7.3: arrays transposed, element order irrelevant to the grid builder.
        let suffix = [String::new(), format!("_{k}")];
        let find = |base: &str| {
            suffix
                .iter()
                .find_map(|s| dataset(&file, &format!("{base}{s}")))
        };
        let stage = ["u_smoothed", "u_filtered", "u_original", "u"]
            .into_iter()
            .find_map(|s| Some((s, find(s)?, find(&s.replacen('u', "v", 1))?)));
        let (Some(x), Some(y), Some((name, u, v))) = (find("x"), find("y"), stage) else {
            return Err(input.err("no x, y, u, v datasets (MAT 7.3 cell arrays are not read yet)"));
        };
        let tv = find(
            &name
                .replacen('u', "typevector", 1)
                .replace("smoothed", "filtered"),
        );
        for i in 0..x.1.len() {
            let t = tv.as_ref().map_or(1.0, |t| t.1[i]);
            push([x.1[i], y.1[i], u.1[i], v.1[i], t])?;
        }
        "mat73"
    };
    let mut meta = input.meta(Vec::new());
    meta.source.aux.insert("container".into(), format.into());
    if format == "mat73" {
        meta.y_down = input.opts.y_down.unwrap_or(true);
    }
    input.set_units(&mut meta, "px", "px/frame")?;
    build(rows, meta)
}
