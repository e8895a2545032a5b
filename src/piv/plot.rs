//! Comparison figure (`compare.svg`, `compare.png`): scalar cells, quiver, body, vortex markers.

use anyhow::{Result, bail, ensure};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{
    BAR, Draw, centred, clip, color_of, colour_bar, edges, font, left_aligned, quantile,
    robust_range,
};
pub use crate::plot::{ColorScale, write_png, write_svg};
/// Pixel height of the figure.
const FIG_H: u32 = 640;
/// Narrowest and widest panel, in pixels.
const PANEL_W: (u32, u32) = (600, 900);
/// Minimum figure width, so that a single panel still gives ≥ 800×600.
const MIN_W: u32 = 900;
/// Height under the plot for x ticks and label.
const X_LAB: u32 = 50;
/// Width left of the plot for y ticks and label.
const Y_LAB: u32 = 72;
/// Height of the title line above each plot.
const TITLE_H: u32 = 36;
/// Height of the caption line under the plots.
const CAPTION_H: u32 = 44;
/// Gap left of the colour bar, and spacing right of it.
const BAR_GAP: (u32, u32) = (14, 16);
/// Colour of invalid (masked, NaN) cells.
const INVALID: RGBColor = RGBColor(200, 200, 200);
/// Most arrows drawn along one grid row.
const MAX_ARROWS_PER_ROW: usize = 40;
/// Length of the 95th-percentile-speed arrow in (displayed) grid spacings.
const ARROW_SPACINGS: f64 = 1.5;
/// One panel: a scalar as filled cells, optionally the (u, v) quiver on top.
pub struct Panel<'a> {
    /// Title above the panel.
    pub title: &'a str,
    /// x velocity, row-major `iy * nx + ix`.
    pub u: &'a [f64],
    /// y velocity, row-major.
    pub v: &'a [f64],
    /// Scalar coloured under the arrows, row-major.
    pub scalar: &'a [f64],
    /// Colour-bar label; panels with equal label and scale share one colour range.
    pub scalar_label: &'a str,
    /// Colour map of the scalar.
    pub scale: ColorScale,
    /// Valid nodes; invalid ones are drawn light grey without an arrow.
    pub valid: &'a [bool],
    /// Whether to draw the quiver.
    pub arrows: bool,
}

/// A vortex marker: red for `gamma > 0`, blue for `gamma < 0`, radius ∝ sqrt(|gamma|).
pub struct Marker {
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Circulation.
    pub gamma: f64,
}

/// A figure of panels side by side on the same grid, with one caption line.
pub struct Figure<'a> {
    /// Ascending node x coordinates.
    pub x: &'a [f64],
    /// Ascending node y coordinates.
    pub y: &'a [f64],
    /// Panels, left to right.
    pub panels: Vec<Panel<'a>>,
    /// Body outline (polyline), drawn in every panel.
    pub body: &'a [(f64, f64)],
    /// Vortex markers per panel (may be shorter than `panels`).
    pub markers: Vec<Vec<Marker>>,
    /// x-axis label.
    pub x_label: &'a str,
    /// y-axis label.
    pub y_label: &'a str,
    /// Caption under the panels.
    pub caption: &'a str,
}

/// Pixel geometry of a figure.
struct Layout {
    w: u32,
    h: u32,
    panel_w: u32,
    px_per_unit: f64,
    pw: u32,
    ph: u32,
    top: u32,
}

/// Validates the figure's shapes and lays it out: panels as wide as equal aspect at full
/// height needs, within [`PANEL_W`].
fn layout(fig: &Figure) -> Result<Layout> {
    for (name, a) in [("x", fig.x), ("y", fig.y)] {
        ensure!(a.len() >= 2, "plot: {name} axis needs at least 2 nodes");
        ensure!(
            a.iter().all(|t| t.is_finite()) && a.windows(2).all(|w| w[1] > w[0]),
            "plot: {name} axis must be finite and strictly ascending"
        );
    }
    ensure!(!fig.panels.is_empty(), "plot: no panels");
    ensure!(
        fig.markers.len() <= fig.panels.len(),
        "plot: more marker lists than panels"
    );
    let n = fig.x.len() * fig.y.len();
    for p in &fig.panels {
        for (name, len) in [
            ("u", p.u.len()),
            ("v", p.v.len()),
            ("scalar", p.scalar.len()),
            ("valid", p.valid.len()),
        ] {
            if len != n {
                bail!(
                    "plot: panel '{}': {name} has {len} values, grid has {n}",
                    p.title
                );
            }
        }
    }
    let (ex, ey) = (edges(fig.x), edges(fig.y));
    let (lx, ly) = (ex[ex.len() - 1] - ex[0], ey[ey.len() - 1] - ey[0]);
    let right = BAR_GAP.0 + BAR.0 + BAR.1 + BAR.2 + BAR_GAP.1;
    let avail_h = (FIG_H - 20 - TITLE_H - X_LAB - CAPTION_H) as f64;
    let fill_w = (avail_h * lx / ly) as u32 + Y_LAB + right;
    let panel_w = fill_w.clamp(PANEL_W.0, PANEL_W.1);
    let w = (panel_w * fig.panels.len() as u32).max(MIN_W);
    let avail_w = (panel_w - Y_LAB - right) as f64;
    let px_per_unit = (avail_w / lx).min(avail_h / ly);
    let (pw, ph) = ((px_per_unit * lx) as u32, (px_per_unit * ly) as u32);
    let top = (FIG_H - (TITLE_H + ph + X_LAB + CAPTION_H)) / 2;
    Ok(Layout {
        w,
        h: FIG_H,
        panel_w,
        px_per_unit,
        pw,
        ph,
        top,
    })
}

/// Colour range `(lo, hi)` of a panel, shared by panels of equal label and scale: the 99th
/// percentile of |scalar| over their valid nodes (symmetric for a diverging scale).
fn scalar_range(fig: &Figure, p: &Panel) -> (f64, f64) {
    let values = fig
        .panels
        .iter()
        .filter(|q| q.scalar_label == p.scalar_label && q.scale == p.scale)
        .flat_map(|q| q.scalar.iter().zip(q.valid).filter(|t| *t.1).map(|t| *t.0));
    robust_range(values, p.scale)
}

/// Quiver layout shared by all panels: node stride and data length per unit speed.
struct Quiver {
    stride: usize,
    per_speed: f64,
    reference: f64,
    decimals: usize,
}

/// Thins to at most [`MAX_ARROWS_PER_ROW`] per row and scales the 95th-percentile speed over
/// all quiver panels to [`ARROW_SPACINGS`] displayed spacings; `None` without any speed.
fn quiver(fig: &Figure) -> Option<Quiver> {
    let (nx, ny) = (fig.x.len(), fig.y.len());
    let stride = nx.div_ceil(MAX_ARROWS_PER_ROW);
    let h = ((fig.x[nx - 1] - fig.x[0]) / (nx - 1) as f64)
        .min((fig.y[ny - 1] - fig.y[0]) / (ny - 1) as f64);
    let speeds: Vec<f64> = fig
        .panels
        .iter()
        .filter(|p| p.arrows)
        .flat_map(|p| {
            (0..nx * ny)
                .filter(|&k| p.valid[k])
                .map(|k| p.u[k].hypot(p.v[k]))
        })
        .collect();
    let p95 = quantile(speeds, 0.95).filter(|s| *s > 0.0)?;
    let exp = p95.log10().floor();
    let mag = 10f64.powf(exp);
    let reference = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .take_while(|r| *r <= p95)
        .last()
        .unwrap_or(mag);
    Some(Quiver {
        stride,
        per_speed: ARROW_SPACINGS * h * stride as f64 / p95,
        reference,
        decimals: (-exp).max(0.0) as usize,
    })
}

/// Arrow polyline (head, tip, other head, tip, tail) of vector `(du, dv)` centred on `(x, y)`.
fn arrow(x: f64, y: f64, du: f64, dv: f64) -> Vec<(f64, f64)> {
    let (tip, tail) = ((x + du / 2.0, y + dv / 2.0), (x - du / 2.0, y - dv / 2.0));
    let (c, s) = (25f64.to_radians().cos(), 25f64.to_radians().sin());
    let (hx, hy) = (-0.3 * du, -0.3 * dv);
    let head = |sign: f64| {
        (
            tip.0 + c * hx - sign * s * hy,
            tip.1 + sign * s * hx + c * hy,
        )
    };
    vec![head(1.0), tip, head(-1.0), tip, tail]
}

/// Draws the whole figure on any plotters backend.
fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure, lay: &Layout) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let quiver = quiver(fig);
    let (ex, ey) = (edges(fig.x), edges(fig.y));
    let bounds = (ex[0], ex[ex.len() - 1], ey[0], ey[ey.len() - 1]);
    let (pw, ph, top) = (lay.pw, lay.ph, lay.top);
    let block_w = Y_LAB + pw + BAR_GAP.0 + BAR.0 + BAR.1 + BAR.2;
    let max_gamma = fig
        .markers
        .iter()
        .flatten()
        .map(|m| m.gamma.abs())
        .fold(0.0, f64::max);
    let nx = fig.x.len();
    let mut first_left = 0;
    for (i, p) in fig.panels.iter().enumerate() {
        let left = i as u32 * lay.panel_w + (lay.panel_w - block_w) / 2;
        if i == 0 {
            first_left = left;
        }
        let range = scalar_range(fig, p);
        let title_at = ((left + Y_LAB + pw / 2) as i32, (top + TITLE_H / 2) as i32);
        root.draw_text(p.title, &centred(22.0), title_at)?;
        let area = root
            .clone()
            .shrink((left, top + TITLE_H), (Y_LAB + pw, ph + X_LAB));
        let mut chart = ChartBuilder::on(&area)
            .x_label_area_size(X_LAB)
            .y_label_area_size(Y_LAB)
            .build_cartesian_2d(bounds.0..bounds.1, bounds.2..bounds.3)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(6)
            .y_labels(6)
            .x_desc(fig.x_label)
            .y_desc(fig.y_label)
            .label_style(font(15.0))
            .axis_desc_style(font(18.0))
            .draw()?;
        chart.draw_series((0..nx * fig.y.len()).map(|k| {
            let (ix, iy) = (k % nx, k / nx);
            let color = if p.valid[k] && p.scalar[k].is_finite() {
                color_of(p.scale, range, p.scalar[k])
            } else {
                INVALID
            };
            Rectangle::new([(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])], color.filled())
        }))?;
        if let (true, Some(q)) = (p.arrows, &quiver) {
            let first = q.stride / 2;
            let arrows = (0..nx * fig.y.len()).flat_map(|k| {
                let (ix, iy) = (k % nx, k / nx);
                let on = ix % q.stride == first && iy % q.stride == first;
                let (du, dv) = (p.u[k] * q.per_speed, p.v[k] * q.per_speed);
                let ok = on && p.valid[k] && du.is_finite() && dv.is_finite();
                let runs = if ok && du.hypot(dv) > 0.0 {
                    clip(&arrow(fig.x[ix], fig.y[iy], du, dv), bounds)
                } else {
                    Vec::new()
                };
                runs.into_iter().map(|r| PathElement::new(r, BLACK))
            });
            chart.draw_series(arrows)?;
        }
        let body = clip(fig.body, bounds).into_iter();
        chart.draw_series(body.map(|r| PathElement::new(r, BLACK.stroke_width(2))))?;
        for m in fig.markers.get(i).into_iter().flatten() {
            let rel = if max_gamma > 0.0 {
                (m.gamma.abs() / max_gamma).sqrt()
            } else {
                0.0
            };
            let r = (4.0 + 10.0 * rel) as i32;
            let fill = if m.gamma > 0.0 {
                RGBColor(214, 39, 40)
            } else {
                RGBColor(31, 119, 180)
            };
            chart.draw_series([
                Circle::new((m.x, m.y), r, fill.filled()),
                Circle::new((m.x, m.y), r, BLACK.stroke_width(2)),
            ])?;
        }
        let bar_left = left + Y_LAB + pw + BAR_GAP.0;
        let bar = root
            .clone()
            .shrink((bar_left, top + TITLE_H), (BAR.0 + BAR.1 + BAR.2, ph));
        colour_bar(&bar, p.scale, range, p.scalar_label)?;
    }
    let baseline = (top + TITLE_H + ph + X_LAB + CAPTION_H / 2) as i32;
    root.draw_text(
        fig.caption,
        &left_aligned(17.0),
        (first_left as i32, baseline),
    )?;
    if let Some(q) = quiver {
        let len = q.reference * q.per_speed * lay.px_per_unit;
        let label = format!("|q| = {:.*}", q.decimals, q.reference);
        let x = (lay.w - first_left) as f64 - len - 110.0;
        let pts = arrow(x + len / 2.0, baseline as f64, len, 0.0)
            .into_iter()
            .map(|(a, b)| (a.round() as i32, b.round() as i32));
        root.draw(&PathElement::new(
            pts.collect::<Vec<_>>(),
            BLACK.stroke_width(2),
        ))?;
        root.draw_text(
            &label,
            &left_aligned(17.0),
            ((x + len) as i32 + 10, baseline),
        )?;
    }
    Ok(())
}

impl Draw for Figure<'_> {
    fn size(&self) -> Result<(u32, u32)> {
        let lay = layout(self)?;
        Ok((lay.w, lay.h))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw(root, self, &layout(self)?)
    }
}
