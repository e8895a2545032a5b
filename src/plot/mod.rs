//! Figures drawn by the tool itself (plotters, SVG and PNG with a bundled font): the shared
//! drawing kit (font, colour maps, colour bars, line and space-time charts, clipping, atomic
//! PNG/SVG output), the figures of a recording (`undulate plot`) and of the validation anchors
//! (`undulate validate --plots`). The PIV comparison figure (`piv::plot`) uses the same kit.

pub mod anchors;
pub mod chart;
pub mod recording;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{Context, Result, ensure};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`), needed for bitmap text.
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
/// Font family name under which [`FONT`] is registered.
const FAMILY: &str = "sans-serif";
/// Diverging map (ColorBrewer RdBu, reversed): blue negative, white zero, red positive.
const RDBU: [(u8, u8, u8); 11] = [
    (5, 48, 97),
    (33, 102, 172),
    (67, 147, 195),
    (146, 197, 222),
    (209, 229, 240),
    (247, 247, 247),
    (253, 219, 199),
    (244, 165, 130),
    (214, 96, 77),
    (178, 24, 43),
    (103, 0, 31),
];
/// Sequential map (viridis, 9 anchors), dark at 0.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 45, 123),
    (59, 82, 139),
    (44, 114, 142),
    (33, 145, 140),
    (40, 174, 128),
    (94, 201, 98),
    (173, 220, 48),
    (253, 231, 37),
];

/// Which files a figure is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Png,
    Svg,
    Both,
}

impl Format {
    /// The file extensions this format writes.
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Format::Png => &["png"],
            Format::Svg => &["svg"],
            Format::Both => &["png", "svg"],
        }
    }
}

/// How a scalar is coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorScale {
    /// Symmetric about 0 (vorticity, dp, Gamma): blue < 0 < red.
    Diverging,
    /// From 0 upwards (|Δq|).
    Sequential,
}

/// Something that draws itself, at a fixed pixel size, on any plotters backend.
pub trait Draw {
    /// Width and height in pixels.
    fn size(&self) -> Result<(u32, u32)>;
    /// Draws the whole figure on `root` (of [`Draw::size`]).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Writes the figure as SVG (atomically).
pub fn write_svg(fig: &impl Draw, path: &Path) -> Result<()> {
    let (w, h) = fig.size()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        register()?;
        root.fill(&WHITE)?;
        fig.draw(&root)?;
        root.present()?;
    }
    write_atomic(path, svg.as_bytes())
}

/// Writes the figure as an 8-bit RGB PNG (atomically).
pub fn write_png(fig: &impl Draw, path: &Path) -> Result<()> {
    let (w, h) = fig.size()?;
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        register()?;
        root.fill(&WHITE)?;
        fig.draw(&root)?;
        root.present()?;
    }
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header()?;
    writer.write_image_data(&rgb)?;
    writer.finish()?;
    write_atomic(path, &bytes)
}

/// A figure file written, and its size in pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    pub path: PathBuf,
    pub size: (u32, u32),
}

impl std::fmt::Display for Written {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}x{})",
            self.path.display(),
            self.size.0,
            self.size.1
        )
    }
}

/// Writes `fig` as `<dir>/<stem>.<ext>` for each extension of `format`.
pub fn write(fig: &impl Draw, dir: &Path, stem: &str, format: Format) -> Result<Vec<Written>> {
    let size = fig.size()?;
    let mut out = Vec::new();
    for ext in format.extensions() {
        let path = dir.join(format!("{stem}.{ext}"));
        match *ext {
            "png" => write_png(fig, &path)?,
            _ => write_svg(fig, &path)?,
        }
        out.push(Written { path, size });
    }
    Ok(out)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?;
    let tmp = path.with_file_name(format!(".{}.tmp", name.to_string_lossy()));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow::Error::new(e).context(format!("renaming to {}", path.display()))
    })
}

/// Registers the bundled font once (text layout needs it on every backend).
fn register() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    ensure!(ok, "plot: bundled font could not be loaded");
    Ok(())
}

/// Text style of the given pixel size in the bundled font.
pub fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

/// Text anchored at its centre.
pub fn centred(size: f64) -> TextStyle<'static> {
    font(size).pos(Pos::new(HPos::Center, VPos::Center))
}

/// Text anchored at its left end, vertically centred.
pub fn left_aligned(size: f64) -> TextStyle<'static> {
    font(size).pos(Pos::new(HPos::Left, VPos::Center))
}

/// The `p`-quantile (0..=1) of finite values, by nearest rank.
pub fn quantile(mut v: Vec<f64>, p: f64) -> Option<f64> {
    v.retain(|t| t.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[((v.len() - 1) as f64 * p).round() as usize])
}

/// Colour range `(lo, hi)` of `values` on `scale`: the 99th percentile of |value|
/// (symmetric for a diverging scale), so that a few extreme values (an impulsive start, a
/// vortex core) do not wash the map out; 1 when all are zero.
pub fn robust_range(values: impl Iterator<Item = f64>, scale: ColorScale) -> (f64, f64) {
    let m = quantile(values.map(f64::abs).collect(), 0.99)
        .filter(|m| *m > 0.0)
        .unwrap_or(1.0);
    match scale {
        ColorScale::Diverging => (-m, m),
        ColorScale::Sequential => (0.0, m),
    }
}

/// Piecewise-linear colour of `t` ∈ [0, 1] through `anchors`.
fn colormap(anchors: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let s = t.clamp(0.0, 1.0) * (anchors.len() - 1) as f64;
    let i = (s.floor() as usize).min(anchors.len() - 2);
    let f = s - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (anchors[i], anchors[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The diverging map's colour of `t` in [0, 1] (0.5 white) as RGB bytes, for other outputs
/// (the Rerun vorticity images) to colour as the figures do.
pub fn diverging_rgb(t: f64) -> [u8; 3] {
    let c = colormap(&RDBU, t);
    [c.0, c.1, c.2]
}

/// Colour of `s` in the range `(lo, hi)` on `scale`.
pub fn color_of(scale: ColorScale, (lo, hi): (f64, f64), s: f64) -> RGBColor {
    let t = (s - lo) / (hi - lo);
    match scale {
        ColorScale::Diverging => colormap(&RDBU, t),
        ColorScale::Sequential => colormap(&VIRIDIS, t),
    }
}

/// Cell edges around ascending nodes: midpoints, half a spacing beyond the ends (a single
/// node gets a cell of width 1 around it).
pub fn edges(a: &[f64]) -> Vec<f64> {
    let n = a.len();
    if n < 2 {
        return a.iter().flat_map(|&x| [x - 0.5, x + 0.5]).collect();
    }
    let mut e = vec![a[0] - 0.5 * (a[1] - a[0])];
    e.extend(a.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(a[n - 1] + 0.5 * (a[n - 1] - a[n - 2]));
    e
}

/// Liang–Barsky clip of a polyline to `[x0, x1] × [y0, y1]`: the visible runs.
pub fn clip(poly: &[(f64, f64)], (x0, x1, y0, y1): (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for s in poly.windows(2) {
        let (a, b) = (s[0], s[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let sides = [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ];
        let visible = sides.iter().all(|&(p, q)| {
            if p == 0.0 {
                return q >= 0.0;
            }
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            t0 <= t1
        });
        if !visible {
            open = false;
            continue;
        }
        let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
        if !(open && t0 == 0.0) {
            runs.push(vec![at(t0)]);
        }
        if let Some(run) = runs.last_mut() {
            run.push(at(t1));
        }
        open = t1 == 1.0;
    }
    runs
}

/// Pixel sizes of a colour bar: the bar, its tick labels, its label.
pub const BAR: (u32, u32, u32) = (20, 56, 26);

/// Draws a vertical colour bar of `scale` over `range` with `label` (rotated) in `area`,
/// which is [`BAR`]`.0 + .1 + .2` pixels wide.
pub fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: ColorScale,
    range: (f64, f64),
    label: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    let bar = area.clone().shrink((0, 0), (BAR.0 + BAR.1, h));
    let mut cb = ChartBuilder::on(&bar)
        .set_label_area_size(LabelAreaPosition::Right, BAR.1)
        .build_cartesian_2d(0.0..1.0, range.0..range.1)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(7)
        .label_style(font(15.0))
        .draw()?;
    let steps = 128;
    let level = |j: usize| range.0 + (range.1 - range.0) * j as f64 / steps as f64;
    cb.draw_series((0..steps).map(|j| {
        let c = color_of(scale, range, 0.5 * (level(j) + level(j + 1)));
        Rectangle::new([(0.0, level(j)), (1.0, level(j + 1))], c.filled())
    }))?;
    cb.draw_series([Rectangle::new([(0.0, range.0), (1.0, range.1)], BLACK)])?;
    let style = font(18.0)
        .transform(FontTransform::Rotate270)
        .pos(Pos::new(HPos::Center, VPos::Center));
    let at = ((w - BAR.2 / 2) as i32, (h / 2) as i32);
    area.draw_text(label, &style, at)?;
    Ok(())
}
