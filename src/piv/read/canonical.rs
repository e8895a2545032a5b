//! The converter's interchange format: OpenPIV-6 TSV with `# key value` lines (spec piv.md 5.2).

use super::Input;
use super::grid::build;
use super::openpiv::table;
use crate::piv::error::PivError;
use crate::piv::field::PivField;

/// Read a canonical file: units, y axis, time from the `#` keys (spec piv.md 5.2).
pub fn read(input: &Input) -> Result<PivField, PivError> {
    input.single_frame()?;
    let t = table(input, &input.text())?;
    let key = |k: &str| {
        t.header.iter().find_map(|h| {
            let mut it = h.trim_start_matches('#').split_whitespace();
            (it.next() == Some(k)).then(|| it.collect::<Vec<_>>().join(" "))
        })
    };
    let num = |k: &str| -> Result<Option<f64>, PivError> {
        key(k)
            .map(|s| {
                s.parse()
                    .map_err(|_| input.err(format!("'{s}' is not a number ({k})")))
            })
            .transpose()
    };
    let mut meta = input.meta(t.header.clone());
    meta.pulse_dt_s = input.opts.pulse_dt.or(num("pulse_dt_s")?);
    meta.time_s = num("time_s")?;
    meta.source.frame = num("frame")?.map(|f| f as u64).or(meta.source.frame);
    if input.opts.y_down.is_none() {
        meta.y_down = key("y_axis").as_deref() == Some("down");
    }
    let length = key("length_unit").unwrap_or_else(|| "m".into());
    let velocity = key("velocity_unit").unwrap_or_else(|| "m/s".into());
    input.set_units(&mut meta, &length, &velocity)?;
    build(t.rows, meta)
}
