//! Unit strings of the file headers to canonical units and SI factors (spec piv.md 2.1).

use crate::piv::field::{LengthUnit, VelocityUnit};

/// Length unit and factor to that unit (mm → m ×1e-3) (spec piv.md 2.1).
pub fn length(unit: &str) -> Result<(LengthUnit, f64), String> {
    Ok(match unit.trim().to_ascii_lowercase().as_str() {
        "m" => (LengthUnit::Metre, 1.0),
        "mm" => (LengthUnit::Metre, 1e-3),
        "cm" => (LengthUnit::Metre, 1e-2),
        "um" | "µm" => (LengthUnit::Metre, 1e-6),
        "px" | "pix" | "pixel" | "pixels" => (LengthUnit::Pixel, 1.0),
        other => return Err(format!("unknown length unit '{other}'")),
    })
}

/// Velocity unit and factor; `px/deltat` needs the pulse separation, `m/frame` the frame
/// interval (spec piv.md 2.1, 2.3, 2.6).
pub fn velocity(
    unit: &str,
    pulse_dt_s: Option<f64>,
    frame_dt: Option<f64>,
) -> Result<(VelocityUnit, f64), String> {
    Ok(match unit.trim().to_ascii_lowercase().as_str() {
        "m/s" => (VelocityUnit::MetrePerSecond, 1.0),
        "mm/s" => (VelocityUnit::MetrePerSecond, 1e-3),
        "cm/s" => (VelocityUnit::MetrePerSecond, 1e-2),
        "px" | "pix" | "pixel" | "pixels" | "px/frame" | "pix/frame" | "pixel/frame" => {
            (VelocityUnit::PixelPerFrame, 1.0)
        }
        "px/deltat" | "pixel/deltat" => match pulse_dt_s {
            Some(dt_s) => (VelocityUnit::PixelPerDeltaT { dt_s }, 1.0),
            None => {
                return Err("px/ΔT velocities need the pulse separation: pass --pulse-dt".into());
            }
        },
        "m/frame" => match frame_dt {
            Some(dt) => (VelocityUnit::MetrePerSecond, 1.0 / dt),
            None => return Err("m/frame velocities need --frame-dt".into()),
        },
        other => return Err(format!("unknown velocity unit '{other}'")),
    })
}
