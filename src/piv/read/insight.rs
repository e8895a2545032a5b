//! TSI Insight `.vec`: the Tecplot grammar on one header line plus Insight's aux keys (spec piv.md 2.3).

use super::grid::Meta;
use std::collections::BTreeMap;

/// Apply `MicrosecondsPerDeltaT` (pulse separation) and `TimeUnit="deltaT"` (px per ΔT) (spec piv.md 2.3).
pub fn adjust(aux: &BTreeMap<String, String>, meta: &mut Meta, velocity_unit: &mut String) {
    let dt_us = aux
        .get("MicrosecondsPerDeltaT")
        .and_then(|s| s.parse::<f64>().ok());
    if meta.pulse_dt_s.is_none() {
        meta.pulse_dt_s = dt_us.map(|us| us * 1e-6);
    }
    let per_dt = aux
        .get("TimeUnit")
        .is_some_and(|t| t.eq_ignore_ascii_case("deltaT"));
    if per_dt && velocity_unit.to_ascii_lowercase().starts_with("pix") {
        *velocity_unit = "pixel/deltaT".into();
    }
}
