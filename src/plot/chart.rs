//! Charts stacked in one figure: lines against a common abscissa, space-time maps (a scalar
//! over s and t as coloured cells), and scatter plots of coloured points with an outline at
//! equal aspect (the wake). One unit per panel: quantities of different units go in panels of
//! their own.

use anyhow::{Result, ensure};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    BAR, ColorScale, Draw, centred, clip, color_of, colour_bar, edges, font, left_aligned,
    robust_range,
};

/// Width of every figure, in pixels.
const FIG_W: u32 = 1100;
/// Height of a line or map panel.
const PANEL_H: u32 = 400;
/// Height of the figure's title line, and of its caption line.
const HEAD_H: (u32, u32) = (40, 34);
/// Height under a plot for x ticks and label; width left of it for y ticks and label.
const LAB: (u32, u32) = (52, 86);
/// Height of a panel's title line above the plot.
const TITLE_H: u32 = 30;
/// Space right of a plot: without, and with a colour bar (gap, bar, spacing).
const RIGHT: (u32, u32) = (30, 14 + BAR.0 + BAR.1 + BAR.2 + 16);
/// Most rows (time levels) drawn in a space-time map; more are thinned evenly.
const MAX_ROWS: usize = 240;
/// Line colours, in series order (tab10).
const LINES: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// One line of a [`Lines`] panel.
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// Points in abscissa order.
    pub points: Vec<(f64, f64)>,
}

/// Lines of one unit against a common abscissa.
pub struct Lines {
    pub title: String,
    pub x_label: String,
    /// The y axis label, with its unit.
    pub y_label: String,
    pub series: Vec<Series>,
}

/// A scalar over a space coordinate (x) and time (y), one row per time level.
pub struct Map {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Colour-bar label, with its unit.
    pub label: String,
    /// Colour map; its range is the 99th percentile of |value| after the first 2 % of rows.
    pub scale: ColorScale,
    /// Rows in ascending time: (time, positions in ascending order, values).
    pub rows: Vec<(f64, Vec<f64>, Vec<f64>)>,
}

/// Points coloured by a scalar, with an outline, at equal aspect.
pub struct Scatter {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Colour-bar label, with its unit.
    pub label: String,
    /// (x, y, value) of each point, coloured on a diverging scale.
    pub points: Vec<(f64, f64, f64)>,
    /// Polyline drawn on top (the body).
    pub outline: Vec<(f64, f64)>,
}

/// A panel of a [`Figure`].
pub enum Chart {
    Lines(Lines),
    Map(Map),
    Scatter(Scatter),
}

/// Panels stacked vertically under a title, with a caption under them.
pub struct Figure {
    pub title: String,
    pub charts: Vec<Chart>,
    pub caption: String,
}

/// Axis range `(lo, hi)` of time series (values in time order) that the start-up does not
/// set: each series without its first 2 % (at least its first value, the impulsive start's
/// spike), widened by 5 %; the whole series where it has one value; never empty.
pub fn robust_axis(series: &[&[f64]]) -> (f64, f64) {
    let (lo, hi) = extent(series.iter().flat_map(|s| {
        let skip = if s.len() > 1 {
            (s.len() / 50).max(1)
        } else {
            0
        };
        s[skip..].iter().copied()
    }));
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Extent `(lo, hi)` of finite values, or (0, 1) without any; never empty.
fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    match (lo.is_finite(), hi > lo) {
        (true, true) => (lo, hi),
        (true, false) => (lo - 0.5, lo + 0.5),
        _ => (0.0, 1.0),
    }
}

impl Scatter {
    /// Data window `(x0, x1, y0, y1)` and plot height for equal aspect at plot width `pw`:
    /// the points and outline with a 5 % margin, the plot between 220 and 640 px high, the
    /// shorter side widened to keep the aspect.
    fn window(&self, pw: u32) -> ((f64, f64, f64, f64), u32) {
        let xs = self
            .points
            .iter()
            .map(|p| p.0)
            .chain(self.outline.iter().map(|p| p.0));
        let ys = self
            .points
            .iter()
            .map(|p| p.1)
            .chain(self.outline.iter().map(|p| p.1));
        let ((x0, x1), (y0, y1)) = (extent(xs), extent(ys));
        let (mx, my) = (0.05 * (x1 - x0), 0.05 * (y1 - y0));
        let (x0, x1, y0, y1) = (x0 - mx, x1 + mx, y0 - my, y1 + my);
        let ph = ((pw as f64 * (y1 - y0) / (x1 - x0)) as u32).clamp(220, 640);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let aspect = ph as f64 / pw as f64;
        let (hx, hy) = (0.5 * (x1 - x0), 0.5 * (y1 - y0));
        let (hx, hy) = (hx.max(hy / aspect), hy.max(hx * aspect));
        ((cx - hx, cx + hx, cy - hy, cy + hy), ph)
    }
}

impl Chart {
    /// Space right of the plot.
    fn right(&self) -> u32 {
        match self {
            Chart::Lines(_) => RIGHT.0,
            _ => RIGHT.1,
        }
    }

    /// Plot width in pixels.
    fn plot_w(&self) -> u32 {
        FIG_W - LAB.1 - self.right()
    }

    /// Height of the panel: title, plot, x labels.
    fn height(&self) -> u32 {
        let ph = match self {
            Chart::Scatter(s) => s.window(self.plot_w()).1,
            _ => PANEL_H - TITLE_H - LAB.0,
        };
        TITLE_H + ph + LAB.0
    }

    fn title(&self) -> &str {
        match self {
            Chart::Lines(c) => &c.title,
            Chart::Map(c) => &c.title,
            Chart::Scatter(c) => &c.title,
        }
    }

    /// Draws the panel in `area` ([`FIG_W`] by [`Chart::height`]).
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let pw = self.plot_w();
        let ph = self.height() - TITLE_H - LAB.0;
        area.draw_text(
            self.title(),
            &centred(20.0),
            ((LAB.1 + pw / 2) as i32, (TITLE_H / 2) as i32),
        )?;
        let plot = area.clone().shrink((0, TITLE_H), (LAB.1 + pw, ph + LAB.0));
        let bar = || {
            area.clone()
                .shrink((LAB.1 + pw + 14, TITLE_H), (BAR.0 + BAR.1 + BAR.2, ph))
        };
        match self {
            Chart::Lines(c) => draw_lines(&plot, c),
            Chart::Map(c) => {
                // As for lines, the start-up rows do not set the range.
                let skip = if c.rows.len() > 1 {
                    (c.rows.len() / 50).max(1)
                } else {
                    0
                };
                let values = c.rows[skip..].iter().flat_map(|r| r.2.iter().copied());
                let range = robust_range(values, c.scale);
                draw_map(&plot, c, range)?;
                colour_bar(&bar(), c.scale, range, &c.label)
            }
            Chart::Scatter(c) => {
                let range = robust_range(c.points.iter().map(|p| p.2), ColorScale::Diverging);
                draw_scatter(&plot, c, c.window(pw).0, range)?;
                colour_bar(&bar(), ColorScale::Diverging, range, &c.label)
            }
        }
    }
}

/// Axes with ticks and labels on `area` over the window `(x0, x1, y0, y1)`.
fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    x_label: &str,
    y_label: &str,
) -> Result<
    ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .x_label_area_size(LAB.0)
        .y_label_area_size(LAB.1)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(8)
        .y_labels(6)
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(font(15.0))
        .axis_desc_style(font(17.0))
        .draw()?;
    Ok(chart)
}

fn draw_lines<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Lines) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = extent(c.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let ys: Vec<Vec<f64>> = c
        .series
        .iter()
        .map(|s| s.points.iter().map(|p| p.1).collect())
        .collect();
    let (y0, y1) = robust_axis(&ys.iter().map(Vec::as_slice).collect::<Vec<_>>());
    let window = (x0, x1, y0, y1);
    let mut chart = axes(area, window, &c.x_label, &c.y_label)?;
    for (k, s) in c.series.iter().enumerate() {
        let colour = LINES[k % LINES.len()];
        let finite: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let runs = clip(&finite, window);
        chart
            .draw_series(
                runs.into_iter()
                    .map(|r| PathElement::new(r, colour.stroke_width(2))),
            )?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(font(15.0))
        .draw()?;
    Ok(())
}

fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &Map,
    range: (f64, f64),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    ensure!(!c.rows.is_empty(), "plot: '{}' has no rows", c.title);
    let stride = c.rows.len().div_ceil(MAX_ROWS);
    let rows: Vec<&(f64, Vec<f64>, Vec<f64>)> = c.rows.iter().step_by(stride).collect();
    let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let et = edges(&times);
    let (x0, x1) = extent(rows.iter().flat_map(|r| edges(&r.1)));
    let window = (x0, x1, et[0], et[et.len() - 1]);
    let mut chart = axes(area, window, &c.x_label, &c.y_label)?;
    for (i, (_, s, v)) in rows.iter().enumerate() {
        let es = edges(s);
        chart.draw_series(v.iter().enumerate().map(|(k, &value)| {
            Rectangle::new(
                [(es[k], et[i]), (es[k + 1], et[i + 1])],
                color_of(c.scale, range, value).filled(),
            )
        }))?;
    }
    Ok(())
}

fn draw_scatter<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &Scatter,
    window: (f64, f64, f64, f64),
    range: (f64, f64),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mut chart = axes(area, window, &c.x_label, &c.y_label)?;
    chart.draw_series(c.points.iter().map(|&(x, y, g)| {
        Circle::new(
            (x, y),
            3,
            color_of(ColorScale::Diverging, range, g).filled(),
        )
    }))?;
    let outline = clip(&c.outline, window);
    chart.draw_series(
        outline
            .into_iter()
            .map(|r| PathElement::new(r, BLACK.stroke_width(2))),
    )?;
    Ok(())
}

impl Draw for Figure {
    fn size(&self) -> Result<(u32, u32)> {
        ensure!(
            !self.charts.is_empty(),
            "plot: '{}' has no panels",
            self.title
        );
        let panels: u32 = self.charts.iter().map(Chart::height).sum();
        Ok((FIG_W, HEAD_H.0 + panels + HEAD_H.1))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (w, h) = self.size()?;
        root.draw_text(
            &self.title,
            &centred(24.0),
            ((w / 2) as i32, (HEAD_H.0 / 2) as i32),
        )?;
        let mut top = HEAD_H.0;
        for chart in &self.charts {
            let ch = chart.height();
            let area = root.clone().shrink((0, top), (w, ch));
            chart.draw(&area)?;
            top += ch;
        }
        root.draw_text(
            &self.caption,
            &left_aligned(16.0),
            (LAB.1 as i32, (h - HEAD_H.1 / 2) as i32),
        )?;
        Ok(())
    }
}
