//! `undulate validate --plots DIR`: every validation anchor against its reference, one row an
//! anchor: the error (a dot, green within tolerance, red beyond) and the tolerance (a bar) on
//! a log axis, with the reference and computed values beside it.

use std::path::Path;

use anyhow::{Result, ensure};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Draw, Format, Written, centred, font, left_aligned};
use crate::validate::Anchor;

/// Width of the name column, of the log-error plot, and of the values column.
const COLS: (u32, u32, u32) = (560, 520, 330);
/// Height of one anchor's row, of the title and of the x axis.
const ROW_H: (u32, u32, u32) = (24, 44, 56);
/// Smallest error on the axis (an exact match is drawn there).
const FLOOR: f64 = 1e-16;

/// The anchor table as a figure.
pub struct AnchorFigure<'a> {
    pub anchors: &'a [Anchor],
}

impl Draw for AnchorFigure<'_> {
    fn size(&self) -> Result<(u32, u32)> {
        ensure!(!self.anchors.is_empty(), "plot: no anchors");
        let rows = self.anchors.len() as u32;
        Ok((COLS.0 + COLS.1 + COLS.2, ROW_H.1 + rows * ROW_H.0 + ROW_H.2))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = self.size()?;
        let n = self.anchors.len();
        let passed = self.anchors.iter().filter(|a| a.passed()).count();
        let title = format!("validation anchors: error against tolerance ({passed} of {n} pass)");
        root.draw_text(
            &title,
            &centred(22.0),
            ((w / 2) as i32, (ROW_H.1 / 2) as i32),
        )?;
        let rows_h = n as u32 * ROW_H.0;
        let plot = root
            .clone()
            .shrink((COLS.0, ROW_H.1), (COLS.1, rows_h + ROW_H.2));
        let hi = self
            .anchors
            .iter()
            .flat_map(|a| [a.error, a.tolerance])
            .filter(|e| e.is_finite())
            .fold(1e-2, f64::max)
            * 10.0;
        let mut chart = ChartBuilder::on(&plot)
            .x_label_area_size(ROW_H.2)
            .build_cartesian_2d((FLOOR..hi).log_scale(), 0.0..n as f64)?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .disable_y_axis()
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(215, 215, 215))
            .x_labels(8)
            .x_label_formatter(&|e| format!("{e:.0e}"))
            .x_desc("error (relative unless the anchor says otherwise)")
            .label_style(font(14.0))
            .axis_desc_style(font(16.0))
            .draw()?;
        for (i, a) in self.anchors.iter().enumerate() {
            // Row i from the top.
            let y = n as f64 - i as f64 - 0.5;
            let colour = if a.passed() {
                RGBColor(44, 160, 44)
            } else {
                RGBColor(214, 39, 40)
            };
            let tol = a.tolerance.max(FLOOR);
            chart.draw_series([PathElement::new(
                [(tol, y - 0.4), (tol, y + 0.4)],
                BLACK.stroke_width(2),
            )])?;
            let err = if a.error.is_finite() {
                a.error.max(FLOOR)
            } else {
                hi
            };
            chart.draw_series([Circle::new((err, y), 5, colour.filled())])?;
            let mid = (ROW_H.1 + i as u32 * ROW_H.0 + ROW_H.0 / 2) as i32;
            root.draw_text(&a.name, &left_aligned(12.5), (8, mid))?;
            let values = format!("ref {:.6e}  got {:.6e}", a.reference, a.computed);
            root.draw_text(
                &values,
                &left_aligned(12.5),
                ((COLS.0 + COLS.1 + 10) as i32, mid),
            )?;
        }
        let foot = (ROW_H.1 + rows_h + ROW_H.2 / 2) as i32;
        let key = "dot: error (green: within tolerance, red: beyond); bar: tolerance";
        root.draw_text(key, &left_aligned(14.0), (8, foot))?;
        Ok(())
    }
}

/// Writes the anchor figure as `<dir>/anchors.<ext>`; returns the paths.
pub fn plot(anchors: &[Anchor], dir: &Path, format: Format) -> Result<Vec<Written>> {
    std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("creating {}: {e}", dir.display()))?;
    super::write(&AnchorFigure { anchors }, dir, "anchors", format)
}
