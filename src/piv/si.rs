//! Conversion to SI units with an explicit calibration (spec piv.md 2.1).

use crate::piv::error::PivError;
use crate::piv::field::{LengthUnit, PivField, VelocityUnit};

impl PivField {
    /// Convert px → m (needs `--px-size`) and px/frame → m/s (needs `--frame-dt`); px/ΔT uses
    /// the file's pulse separation. Metres are already SI (readers convert mm) (spec piv.md 2.1).
    pub fn to_si(&mut self, px_size: Option<f64>, frame_dt: Option<f64>) -> Result<(), PivError> {
        let file = self.source.path.clone();
        let need_px = |what: &str| {
            px_size
                .ok_or_else(|| PivError::file(&file, format!("{what} in pixels: pass --px-size")))
        };
        let xf = match self.length {
            LengthUnit::Metre => 1.0,
            LengthUnit::Pixel => need_px("coordinates")?,
        };
        let vf = match self.velocity {
            VelocityUnit::MetrePerSecond => 1.0,
            VelocityUnit::PixelPerDeltaT { dt_s } => need_px("velocities")? / dt_s,
            VelocityUnit::PixelPerFrame => {
                let dt = frame_dt.ok_or_else(|| {
                    PivError::file(&file, "velocities in px/frame: pass --frame-dt")
                })?;
                need_px("velocities")? / dt
            }
        };
        self.x
            .iter_mut()
            .chain(self.y.iter_mut())
            .for_each(|c| *c *= xf);
        self.u
            .iter_mut()
            .chain(self.v.iter_mut())
            .for_each(|c| *c *= vf);
        (self.length, self.velocity) = (LengthUnit::Metre, VelocityUnit::MetrePerSecond);
        Ok(())
    }
}
