//! The sampled field as Rerun entities under `field/` (spec piv.md 6, `field --rrd`): the
//! velocity as arrows from the valid nodes, the vorticity as an image laid on the grid, and
//! the body outline, at the step's `step` and `sim_time`, the timelines of the run's own
//! recording. As in the run's flow view and `piv/*` (piv::rerun_out), y = -Z is logged (y =
//! -y for a field in PIV axes), so a lab-frame field overlays the run's `flow/*`.

use super::output::Field;
use crate::Vec2;
use crate::piv::grid::{Grid, ScalarField, VectorField};
use crate::piv::rerun_out::{arrow_scale, arrows, vorticity_image, vorticity_range};
use crate::record::rerun_sink::{RerunSink, Target};
use rerun::blueprint::{Blueprint, Spatial2DView};

/// Entity paths, as the blueprint and the tests know them.
pub mod entity {
    pub const VELOCITY: &str = "field/velocity";
    pub const VORTICITY: &str = "field/vorticity";
    pub const BODY: &str = "field/body";
}

/// Streams `f` and the body outline `body` (in the field's coordinates) to `target`.
pub fn log(f: &Field, body: &[Vec2], target: &Target, name: &str) -> anyhow::Result<()> {
    use entity::*;
    let rec = RerunSink::stream_with_layout(target, name, layout())?;
    rec.set_time_sequence("step", f.step as i64);
    rec.set_duration_secs("sim_time", f.t);
    let grid = Grid {
        x: f.x.clone(),
        y: f.z.clone(),
    };
    let valid: Vec<bool> = f.valid.iter().map(|&v| v != 0).collect();
    let velocity = VectorField {
        grid: grid.clone(),
        u: f.u.clone(),
        v: f.w.clone(),
        valid: valid.clone(),
    };
    let omega = ScalarField {
        grid,
        values: f.omega.clone(),
        valid,
    };
    rec.log(
        VELOCITY,
        &arrows(&velocity, arrow_scale(&velocity))
            .with_colors([rerun::Color::from_rgb(240, 140, 20)]),
    )?;
    let (image, transform) = vorticity_image(&omega, vorticity_range(&[&omega]));
    rec.log(VORTICITY, &image)?;
    rec.log(VORTICITY, &transform)?;
    rec.log(
        BODY,
        &rerun::LineStrips2D::new([body
            .iter()
            .map(|p| [p.x as f32, -p.y as f32])
            .collect::<Vec<_>>()]),
    )?;
    rec.flush_with_timeout(std::time::Duration::from_secs(10))?;
    Ok(())
}

/// One view: the velocity over its vorticity, with the body.
fn layout() -> Blueprint {
    Blueprint::new(
        Spatial2DView::new("field: velocity (orange) over its vorticity (Z up)")
            .with_origin("/field")
            .with_contents(["/field/vorticity/**", "/field/velocity", "/field/body"]),
    )
}
