//! `undulate plot TABLE --x PARAM [--x2 PARAM] --y FIGURE --out FILE.png|svg`: a summary
//! figure of a sweep's table against one swept parameter, one line per value of a second.

use super::SweepError;
use crate::plot::{Draw, font, write_png, write_svg};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Line colours (Okabe-Ito, readable by colour-blind readers).
const COLOURS: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// One line of the figure: its label and (x, y) points in ascending x.
struct Line {
    label: String,
    points: Vec<(f64, f64)>,
}

/// The figure: lines and axis labels.
struct SweepFigure {
    lines: Vec<Line>,
    x: String,
    y: String,
}

/// The named column of the table, or the error naming the flag and the columns there are.
fn column(headers: &csv::StringRecord, name: &str, flag: &str) -> Result<usize, SweepError> {
    headers.iter().position(|h| h == name).ok_or_else(|| {
        SweepError(format!(
            "{flag} {name}: no such column (columns: {})",
            headers.iter().collect::<Vec<_>>().join(", ")
        ))
    })
}

/// Draws `y` against `x` (one line per value of `x2`) from the CSV table `table` (a sweep's
/// results.csv, or its directory) into `out` (.png or .svg).
pub fn plot(table: &Path, x: &str, x2: Option<&str>, y: &str, out: &Path) -> Result<()> {
    let png = match out.extension().and_then(|e| e.to_str()) {
        Some("png") => true,
        Some("svg") => false,
        _ => {
            return Err(SweepError(format!("--out {}: a .png or .svg file", out.display())).into());
        }
    };
    let file = if table.is_dir() {
        table.join("results.csv")
    } else {
        table.to_path_buf()
    };
    let mut reader = csv::Reader::from_path(&file)
        .map_err(|e| SweepError(format!("{}: cannot read the table: {e}", file.display())))?;
    let headers = reader.headers()?.clone();
    let (ix, iy) = (column(&headers, x, "--x")?, column(&headers, y, "--y")?);
    let i2 = x2.map(|n| column(&headers, n, "--x2")).transpose()?;
    let mut lines: Vec<Line> = Vec::new();
    for row in reader.records() {
        let row = row?;
        let number = |i: usize, flag: &str| -> Result<Option<f64>, SweepError> {
            let cell = &row[i];
            if cell.is_empty() {
                return Ok(None);
            }
            cell.parse().map(Some).map_err(|_| {
                SweepError(format!("{flag} {}: '{cell}' is not a number", &headers[i]))
            })
        };
        let (Some(px), Some(py)) = (number(ix, "--x")?, number(iy, "--y")?) else {
            continue;
        };
        let label = i2.map_or(String::new(), |i| format!("{} = {}", &headers[i], &row[i]));
        match lines.iter_mut().find(|l| l.label == label) {
            Some(l) => l.points.push((px, py)),
            None => lines.push(Line {
                label,
                points: vec![(px, py)],
            }),
        }
    }
    if lines.is_empty() {
        return Err(SweepError(format!("{}: no row has both {x} and {y}", file.display())).into());
    }
    for l in &mut lines {
        l.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let fig = SweepFigure {
        lines,
        x: x.to_string(),
        y: y.to_string(),
    };
    if png {
        write_png(&fig, out)
    } else {
        write_svg(&fig, out)
    }
}

/// The range of values with a margin (a twentieth of the span, or of the value when flat).
fn padded(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.05 * lo.abs().max(1e-12)
    };
    (lo - pad, hi + pad)
}

impl Draw for SweepFigure {
    fn size(&self) -> Result<(u32, u32)> {
        Ok((900, 600))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let points = || self.lines.iter().flat_map(|l| l.points.iter());
        let (x0, x1) = padded(points().map(|p| p.0));
        let (y0, y1) = padded(points().map(|p| p.1));
        let mut chart = ChartBuilder::on(root)
            .caption(format!("{} against {}", self.y, self.x), font(24.0))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(self.x.as_str())
            .y_desc(self.y.as_str())
            .label_style(font(15.0))
            .axis_desc_style(font(18.0))
            .draw()?;
        for (i, line) in self.lines.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let series = chart.draw_series(std::iter::once(PathElement::new(
                line.points.clone(),
                colour.stroke_width(2),
            )))?;
            if !line.label.is_empty() {
                series.label(line.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
            chart.draw_series(
                line.points
                    .iter()
                    .map(|&p| Circle::new(p, 4, colour.filled())),
            )?;
        }
        if self.lines.iter().any(|l| !l.label.is_empty()) {
            chart
                .configure_series_labels()
                .label_font(font(15.0))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()?;
        }
        Ok(())
    }
}
