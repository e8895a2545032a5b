//! `undulate plot RECORDING.mcap`: the figures of a recording, for what it has: the force
//! coefficients against time, the wake at a step, the pressure jump dp(s, t), the bending
//! moment M(s, t) (with /beam) and the skin friction (with /drag) as space-time maps, and the
//! recoil against time (when it is active).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Deserialize;

use super::chart::{Chart, Figure, Lines, Map, Scatter, Series};
use super::{ColorScale, Format, Written};
use crate::piv::cli::InputError;
use crate::record::reader::Recording;
use crate::record::{Body, Wake};

/// What `plot` draws and where.
pub struct Options {
    /// Directory the figures go to (created if missing).
    pub out: PathBuf,
    /// Step of the wake figure [default: the last step with /wake].
    pub step: Option<u64>,
    pub format: Format,
}

#[derive(Deserialize)]
struct LoadsRow {
    t: f64,
    sc: Vec<f64>,
    dp: Vec<f64>,
    cl: f64,
    ct: f64,
}

#[derive(Deserialize)]
struct RecoilRow {
    t: f64,
    r_x: f64,
    r_z: f64,
    theta: f64,
    active: bool,
}

#[derive(Deserialize)]
struct DragRow {
    t: f64,
    s: Vec<f64>,
    e_upper: Vec<f64>,
    e_lower: Vec<f64>,
}

#[derive(Deserialize)]
struct BeamRow {
    t: f64,
    s: Vec<f64>,
    m: Vec<f64>,
}

/// The time series of a recording, and the raw /wake and /body messages of the wake's step.
#[derive(Default)]
struct Data {
    loads: Vec<LoadsRow>,
    recoil: Vec<RecoilRow>,
    drag: Vec<DragRow>,
    beam: Vec<BeamRow>,
    wake: Option<Vec<u8>>,
    body: Option<(u64, Vec<u8>)>,
    last_step: u64,
}

/// Reads the recording in one walk; keeps /wake (and /body) only at `step`, or the latest.
fn read(rec: &Recording, step: Option<u64>) -> Result<Data> {
    let mut d = Data::default();
    rec.for_each_data(|topic, at, _, data| {
        let json = || format!("a message on {topic}");
        d.last_step = d.last_step.max(at);
        let wanted = step.is_none_or(|s| s == at);
        match topic {
            "/loads" => d
                .loads
                .push(serde_json::from_slice(data).with_context(json)?),
            "/recoil" => d
                .recoil
                .push(serde_json::from_slice(data).with_context(json)?),
            "/drag" => d
                .drag
                .push(serde_json::from_slice(data).with_context(json)?),
            "/beam" => d
                .beam
                .push(serde_json::from_slice(data).with_context(json)?),
            "/wake" if wanted => d.wake = Some(data.to_vec()),
            "/body" if wanted => d.body = Some((at, data.to_vec())),
            _ => {}
        }
        Ok(())
    })?;
    Ok(d)
}

/// A named column of rows of `R`.
type Column<'a, R> = (&'a str, fn(&R) -> f64);

/// Time series of named columns of `rows`.
fn series<R>(rows: &[R], t: impl Fn(&R) -> f64, columns: &[Column<R>]) -> Vec<Series> {
    columns
        .iter()
        .map(|(label, f)| Series {
            label: label.to_string(),
            points: rows.iter().map(|r| (t(r), f(r))).collect(),
        })
        .collect()
}

/// A line panel against t.
fn lines(title: &str, y_label: &str, series: Vec<Series>) -> Chart {
    Chart::Lines(Lines {
        title: title.into(),
        x_label: "t (l/U)".into(),
        y_label: y_label.into(),
        series,
    })
}

/// A space-time map of a distribution along the body.
fn map(title: &str, label: &str, rows: Vec<(f64, Vec<f64>, Vec<f64>)>) -> Chart {
    Chart::Map(Map {
        title: title.into(),
        x_label: "s (l)".into(),
        y_label: "t (l/U)".into(),
        label: label.into(),
        scale: ColorScale::Diverging,
        rows,
    })
}

/// Under each figure: what the colour and axis ranges mean.
const ROBUST: &str = "Colour ranges: 99th percentile of |value|. Line axes: the run after its first 2 % (the impulsive start); beyond is clipped.";

/// The figures of the recording at `path` into `opts.out`; returns the files written.
pub fn plot(path: &Path, opts: &Options) -> Result<Vec<Written>> {
    let rec = Recording::open(path)?;
    let d = read(&rec, opts.step)?;
    let name = path
        .file_stem()
        .map_or("recording".into(), |s| s.to_string_lossy().into_owned());
    let mut figures: Vec<(&str, Figure)> = Vec::new();
    let figure = |title: String, charts: Vec<Chart>| Figure {
        title,
        charts,
        caption: ROBUST.into(),
    };
    if !d.loads.is_empty() {
        let coefficients = series(&d.loads, |r| r.t, &[("cl", |r| r.cl), ("ct", |r| r.ct)]);
        let title = format!("{name}: force coefficients");
        let chart = lines("lift cl and thrust ct", "coefficient (-)", coefficients);
        figures.push(("coefficients", figure(title, vec![chart])));
        let rows = d.loads.iter().map(|r| (r.t, r.sc.clone(), r.dp.clone()));
        let chart = map("pressure jump dp(s, t)", "dp (rho U^2)", rows.collect());
        figures.push(("dp", figure(format!("{name}: pressure jump"), vec![chart])));
    }
    match (&d.wake, opts.step) {
        (Some(wake), _) => {
            // A 3D body's in its centre plane.
            let w = serde_json::from_slice::<Wake>(wake)
                .context("the /wake message")?
                .section();
            let outline = match &d.body {
                Some((s, body)) if *s == w.step => {
                    let b = serde_json::from_slice::<Body>(body)
                        .context("the /body message")?
                        .section();
                    b.x.into_iter().zip(b.z).collect()
                }
                _ => Vec::new(),
            };
            let points = (0..w.x.len()).map(|k| (w.x[k], w.z[k], w.gamma[k]));
            let chart = Chart::Scatter(Scatter {
                title: format!("wake vortices at step {}, t = {:.4}", w.step, w.t),
                x_label: "X (l)".into(),
                y_label: "Z (l)".into(),
                label: "Gamma (U l)".into(),
                points: points.collect(),
                outline,
            });
            let title = format!("{name}: wake and body");
            figures.push(("wake", figure(title, vec![chart])));
        }
        (None, Some(step)) => {
            return Err(InputError(format!(
                "--step {step}: {} has no /wake at that step (steps 1..={})",
                path.display(),
                d.last_step
            ))
            .into());
        }
        (None, None) => {}
    }
    if !d.beam.is_empty() {
        let rows = d.beam.iter().map(|r| (r.t, r.s.clone(), r.m.clone()));
        let chart = map("bending moment M(s, t)", "M (rho U^2 l^2)", rows.collect());
        figures.push((
            "moment",
            figure(format!("{name}: bending moment"), vec![chart]),
        ));
    }
    if !d.drag.is_empty() {
        let side = |e: fn(&DragRow) -> &Vec<f64>| -> Vec<(f64, Vec<f64>, Vec<f64>)> {
            d.drag
                .iter()
                .map(|r| (r.t, r.s.clone(), e(r).clone()))
                .collect()
        };
        let charts = vec![
            map("upper side", "wall shear E (-)", side(|r| &r.e_upper)),
            map("lower side", "wall shear E (-)", side(|r| &r.e_lower)),
        ];
        let title = format!("{name}: skin friction (wall shear E(s, t), eq 5.14b)");
        figures.push(("friction", figure(title, charts)));
    }
    let active: Vec<RecoilRow> = d.recoil.into_iter().filter(|r| r.active).collect();
    if !active.is_empty() {
        let lengths = series(&active, |r| r.t, &[("r_z", |r| r.r_z), ("r_x", |r| r.r_x)]);
        let angle = series(&active, |r| r.t, &[("theta", |r| r.theta)]);
        let charts = vec![
            lines("recoil displacements", "displacement (l)", lengths),
            lines("recoil rotation", "theta (rad)", angle),
        ];
        figures.push(("recoil", figure(format!("{name}: recoil"), charts)));
    }
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    let mut written = Vec::new();
    for (stem, fig) in &figures {
        written.extend(super::write(fig, &opts.out, stem, opts.format)?);
    }
    Ok(written)
}
