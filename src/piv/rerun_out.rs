//! A comparison as Rerun entities under `piv/` (spec piv.md 5.3): measured, simulated and
//! difference quivers, the two vorticity fields as images placed on the grid, the vortices,
//! and the metrics on the step and sim_time timelines. The 2D view draws y down, so y = -eta
//! is logged, as in the flow views of the run.

use super::compare::{Comparison, Vortex};
use super::grid::{ScalarField, VectorField};
use crate::record::rerun_sink::{RerunSink, Target};
use rerun::blueprint::{Blueprint, Horizontal, Spatial2DView, TimeSeriesView, Vertical};

/// Entity paths, as the blueprint and the tests know them.
pub mod entity {
    pub const MEASURED: &str = "piv/measured";
    pub const SIMULATED: &str = "piv/simulated";
    pub const DIFFERENCE: &str = "piv/difference";
    pub const VORTICITY_MEASURED: &str = "piv/vorticity/measured";
    pub const VORTICITY_SIMULATED: &str = "piv/vorticity/simulated";
    pub const VORTICES_MEASURED: &str = "piv/vortices/measured";
    pub const VORTICES_SIMULATED: &str = "piv/vortices/simulated";
    pub const BODY: &str = "piv/body";
    pub const RI: &str = "piv_metrics/ri";
    pub const MSI: &str = "piv_metrics/msi";
    pub const NRMSE: &str = "piv_metrics/nrmse";
}

/// Streams `c` to `target` (a viewer or a .rrd file).
pub fn log(c: &Comparison, target: &Target, name: &str) -> anyhow::Result<()> {
    use entity::*;
    let rec = RerunSink::stream_with_layout(target, name, layout())?;
    rec.set_time_sequence("step", c.step as i64);
    rec.set_duration_secs("sim_time", c.t);
    let e = &c.measured;
    let scale = arrow_scale(e);
    let diff = VectorField {
        grid: e.grid.clone(),
        u: c.simulated.u.iter().zip(&e.u).map(|(s, e)| s - e).collect(),
        v: c.simulated.v.iter().zip(&e.v).map(|(s, e)| s - e).collect(),
        valid: e
            .valid
            .iter()
            .zip(&c.simulated.valid)
            .map(|(a, b)| *a && *b)
            .collect(),
    };
    for (path, f, colour) in [
        (MEASURED, e, [120, 120, 120]),
        (SIMULATED, &c.simulated, [240, 140, 20]),
        (DIFFERENCE, &diff, [200, 30, 160]),
    ] {
        rec.log(
            path,
            &arrows(f, scale)
                .with_colors([rerun::Color::from_rgb(colour[0], colour[1], colour[2])]),
        )?;
    }
    let range = vorticity_range(&[&c.omega_measured, &c.omega_simulated]);
    for (path, w) in [
        (VORTICITY_MEASURED, &c.omega_measured),
        (VORTICITY_SIMULATED, &c.omega_simulated),
    ] {
        let (image, transform) = vorticity_image(w, range);
        rec.log(path, &image)?;
        rec.log(path, &transform)?;
    }
    for (path, v) in [
        (VORTICES_MEASURED, &c.vortices_measured),
        (VORTICES_SIMULATED, &c.vortices_simulated),
    ] {
        rec.log(path, &points(v))?;
    }
    rec.log(
        BODY,
        &rerun::LineStrips2D::new([c
            .body
            .iter()
            .map(|(x, y)| [*x as f32, -*y as f32])
            .collect::<Vec<_>>()]),
    )?;
    rec.log(RI, &rerun::Scalars::new([c.metrics.ri]))?;
    rec.log(MSI, &rerun::Scalars::new([c.metrics.msi]))?;
    rec.log(NRMSE, &rerun::Scalars::new([c.metrics.nrmse]))?;
    rec.flush_with_timeout(std::time::Duration::from_secs(10))?;
    Ok(())
}

/// The arrow scale that draws the field's longest valid vector 1.5 grid spacings long.
pub(crate) fn arrow_scale(f: &VectorField) -> f64 {
    let spacing = (f.grid.x[f.grid.nx() - 1] - f.grid.x[0]) / (f.grid.nx() - 1) as f64;
    let peak =
        f.u.iter()
            .zip(&f.v)
            .zip(&f.valid)
            .filter(|(_, ok)| **ok)
            .map(|((u, v), _)| u.hypot(*v))
            .fold(0.0, f64::max);
    if peak > 0.0 {
        1.5 * spacing / peak
    } else {
        1.0
    }
}

/// The largest valid |omega| of `fields`, the half-range of their common colour map.
pub(crate) fn vorticity_range(fields: &[&ScalarField]) -> f64 {
    fields
        .iter()
        .flat_map(|w| {
            w.values
                .iter()
                .zip(&w.valid)
                .filter(|(_, ok)| **ok)
                .map(|(v, _)| v.abs())
        })
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE)
}

/// Valid vectors as arrows from their nodes (y = -eta).
pub(crate) fn arrows(f: &VectorField, scale: f64) -> rerun::Arrows2D {
    let (mut origins, mut vectors) = (Vec::new(), Vec::new());
    for k in (0..f.u.len()).filter(|&k| f.valid[k]) {
        let (x, y) = f.grid.position(k);
        origins.push([x as f32, -y as f32]);
        vectors.push([(scale * f.u[k]) as f32, -(scale * f.v[k]) as f32]);
    }
    rerun::Arrows2D::from_vectors(vectors).with_origins(origins)
}

/// Vorticity as an RGB image (diverging map over +-range, invalid grey), one pixel per node,
/// with the transform that lays the pixels on the nodes (row 0 at the top, the largest eta).
pub(crate) fn vorticity_image(w: &ScalarField, range: f64) -> (rerun::Image, rerun::Transform3D) {
    let g = &w.grid;
    let (nx, ny) = (g.nx(), g.ny());
    let mut bytes = Vec::with_capacity(3 * nx * ny);
    for row in 0..ny {
        let iy = ny - 1 - row;
        for ix in 0..nx {
            let k = g.at(ix, iy);
            let rgb = if w.valid[k] {
                crate::plot::diverging_rgb(0.5 + 0.5 * w.values[k] / range)
            } else {
                [200, 200, 200]
            };
            bytes.extend(rgb);
        }
    }
    let hx = (g.x[nx - 1] - g.x[0]) / (nx - 1) as f64;
    let hy = (g.y[ny - 1] - g.y[0]) / (ny - 1) as f64;
    let corner = [
        (g.x[0] - 0.5 * hx) as f32,
        -(g.y[ny - 1] + 0.5 * hy) as f32,
        0.0,
    ];
    (
        rerun::Image::from_rgb24(bytes, [nx as u32, ny as u32]),
        rerun::Transform3D::from_translation_scale(corner, [hx as f32, hy as f32, 1.0]),
    )
}

/// Vortices as points: red clockwise-positive, blue negative, radius growing with sqrt|Gamma|.
fn points(v: &[Vortex]) -> rerun::Points2D {
    let peak = v
        .iter()
        .map(|v| v.gamma.abs())
        .fold(f64::MIN_POSITIVE, f64::max);
    rerun::Points2D::new(v.iter().map(|v| [v.xi as f32, -v.eta as f32]))
        .with_colors(v.iter().map(|v| {
            if v.gamma >= 0.0 {
                rerun::Color::from_rgb(220, 60, 40)
            } else {
                rerun::Color::from_rgb(40, 90, 220)
            }
        }))
        .with_radii(
            v.iter()
                .map(|v| (0.01 + 0.03 * (v.gamma.abs() / peak).sqrt()) as f32),
        )
}

/// The PIV column: the two fields over their vorticity, the difference, and the metrics.
fn layout() -> Blueprint {
    Blueprint::new(Horizontal::new([
        Vertical::new([
            Spatial2DView::new("PIV: measured (grey) over its vorticity")
                .with_origin("/piv")
                .with_contents([
                    "/piv/vorticity/measured/**",
                    "/piv/measured",
                    "/piv/vortices/measured",
                    "/piv/body",
                ])
                .into(),
            Spatial2DView::new("model (orange) over its vorticity")
                .with_origin("/piv")
                .with_contents([
                    "/piv/vorticity/simulated/**",
                    "/piv/simulated",
                    "/piv/vortices/simulated",
                    "/piv/body",
                ])
                .into(),
        ])
        .into(),
        Vertical::new([
            Spatial2DView::new("difference model - PIV")
                .with_origin("/piv")
                .with_contents(["/piv/difference", "/piv/body"])
                .into(),
            TimeSeriesView::new("metrics")
                .with_origin("/piv_metrics")
                .into(),
        ])
        .into(),
    ]))
}
