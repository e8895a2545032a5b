//! The Rerun sink: the same step records as the MCAP sink, as a Rerun stream to a viewer it
//! spawns, to a gRPC address, or to a .rrd file, with a blueprint that lays the views out.
//!
//! Rerun's 2D views draw y downwards; the flow and pressure views log y = -Z and y = -dp so
//! that Z and dp point up on screen. Time series are logged as they are.

use super::{Due, Sink, StepRecord, TopicId};
use anyhow::Context;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, Horizontal, Spatial2DView, TimeSeriesView,
    Vertical,
};
use std::net::{TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::Duration;

/// Where a Rerun stream goes.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// Spawn a viewer (or use the one already listening on the default port).
    Spawn,
    /// Stream to a viewer or server at this gRPC URL, e.g. rerun+http://127.0.0.1:9876/proxy.
    Connect(String),
    /// Write a .rrd file.
    Save(PathBuf),
}

/// Entity paths, as the blueprint and the tests know them.
pub mod entity {
    pub const BODY: &str = "flow/body";
    pub const COLLOCATION: &str = "flow/collocation";
    pub const NORMALS: &str = "flow/normals";
    pub const WAKE: &str = "flow/wake";
    pub const PRESSURE_JUMP: &str = "distributions/dp";
    pub const CL: &str = "coefficients/cl";
    pub const CT: &str = "coefficients/ct";
    pub const RECOIL_R: &str = "recoil/r_z";
    pub const RECOIL_THETA: &str = "recoil/theta";
    pub const RECOIL_RX: &str = "recoil/r_x";
    /// Reduced skin friction E sqrt(s / l) (eq 5.45) on each side, once the boundary layer
    /// exerts drag.
    pub const FRICTION_UPPER: &str = "viscous/upper";
    pub const FRICTION_LOWER: &str = "viscous/lower";
    /// Drag coefficient: total skin friction / (0.5 rho U^2 l).
    pub const CD: &str = "coefficients/cd";
    /// Bending moment M(s) at the nodes, a bar chart over s, when the case has a beam.
    pub const BENDING_MOMENT: &str = "beam/m";
    /// Mechanical power along the body, integrated.
    pub const POWER: &str = "coefficients/power";
}

/// Streams step records to Rerun. A failing viewer never stops the run: the first error is
/// reported once on stderr and later steps are dropped for this sink only.
pub struct RerunSink {
    rec: rerun::RecordingStream,
    broken: bool,
}

/// Host and port of a gRPC URL such as rerun+http://127.0.0.1:9876/proxy.
fn socket_of(url: &str) -> Option<String> {
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    Some(rest.split('/').next()?.to_string())
}

impl RerunSink {
    /// Opens a Rerun stream to `target`. Connecting checks first that something listens at the
    /// address, so an unreachable viewer is an error here (the caller warns and runs on
    /// without it).
    pub fn stream(target: &Target, name: &str) -> anyhow::Result<rerun::RecordingStream> {
        let builder = rerun::RecordingStreamBuilder::new("undulate").recording_name(name);
        Ok(match target {
            Target::Spawn => builder
                .spawn()
                .context("spawning a Rerun viewer (pip install rerun-sdk==0.36.3)")?,
            Target::Connect(url) => {
                let reachable = socket_of(url)
                    .and_then(|s| s.to_socket_addrs().ok())
                    .and_then(|mut a| a.next())
                    .is_some_and(|a| {
                        TcpStream::connect_timeout(&a, Duration::from_secs(1)).is_ok()
                    });
                if !reachable {
                    anyhow::bail!("no Rerun viewer is listening at {url}");
                }
                builder.connect_grpc_opts(url.clone())?
            }
            Target::Save(path) => builder
                .save(path)
                .with_context(|| format!("creating {}", path.display()))?,
        })
    }

    /// The sink of a run, with the run's blueprint.
    pub fn new(target: &Target, case_name: &str) -> anyhow::Result<Self> {
        let rec = Self::stream_with_layout(target, case_name, layout())?;
        Ok(RerunSink { rec, broken: false })
    }

    /// A stream to `target` with `blueprint` as its active and default layout.
    pub fn stream_with_layout(
        target: &Target,
        name: &str,
        blueprint: Blueprint,
    ) -> anyhow::Result<rerun::RecordingStream> {
        let rec = Self::stream(target, name)?;
        blueprint.send(
            &rec,
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )?;
        Ok(rec)
    }

    fn log_step(&self, r: &StepRecord, due: &Due) -> anyhow::Result<()> {
        use entity::*;
        let rec = &self.rec;
        rec.set_time_sequence("step", r.step() as i64);
        rec.set_duration_secs("sim_time", r.t());
        let b = &r.body;
        let l = b.s.last().copied().unwrap_or(1.0);
        if due.get(TopicId::Body) {
            self.log_body(b, l)?;
        }
        if due.get(TopicId::Wake) {
            self.log_wake(&r.wake)?;
        }
        if due.get(TopicId::Loads) {
            let ld = &r.loads;
            rec.log(
                PRESSURE_JUMP,
                &rerun::LineStrips2D::new([up(&ld.sc, &ld.dp)]),
            )?;
            rec.log(CL, &rerun::Scalars::new([ld.cl]))?;
            rec.log(CT, &rerun::Scalars::new([ld.ct]))?;
        }
        if due.get(TopicId::Recoil) {
            rec.log(RECOIL_R, &rerun::Scalars::new([r.recoil.r_z]))?;
            rec.log(RECOIL_THETA, &rerun::Scalars::new([r.recoil.theta]))?;
            rec.log(RECOIL_RX, &rerun::Scalars::new([r.recoil.r_x]))?;
        }
        if let Some(d) = r.drag.as_ref().filter(|_| due.get(TopicId::Drag)) {
            let reduced = |e: &[f64]| -> Vec<f64> {
                e.iter()
                    .zip(&d.s)
                    .map(|(e, s)| e * (s / l).sqrt())
                    .collect()
            };
            for (path, e, colour) in [
                (
                    FRICTION_UPPER,
                    &d.e_upper,
                    rerun::Color::from_rgb(220, 60, 40),
                ),
                (
                    FRICTION_LOWER,
                    &d.e_lower,
                    rerun::Color::from_rgb(40, 90, 220),
                ),
            ] {
                rec.log(
                    path,
                    &rerun::LineStrips2D::new([up(&d.s, &reduced(e))]).with_colors([colour]),
                )?;
            }
            rec.log(CD, &rerun::Scalars::new([d.cd]))?;
        }
        if let Some(beam) = r.beam.as_ref().filter(|_| due.get(TopicId::Beam)) {
            // One bar a node, as wide as the body it stands for.
            let n = beam.s.len();
            let widths = (0..n).map(|k| {
                let (a, b) = (beam.s[k.saturating_sub(1)], beam.s[(k + 1).min(n - 1)]);
                (0.5 * (b - a)) as f32
            });
            rec.log(
                BENDING_MOMENT,
                &rerun::BarChart::new(beam.m.as_slice())
                    .with_abscissa(beam.s.as_slice())
                    .with_widths(widths),
            )?;
            rec.log(POWER, &rerun::Scalars::new([beam.power_total]))?;
        }
        Ok(())
    }

    fn log_body(&self, b: &super::Body, l: f64) -> anyhow::Result<()> {
        use entity::*;
        let rec = &self.rec;
        rec.log(BODY, &rerun::LineStrips2D::new([up(&b.x, &b.z)]))?;
        rec.log(
            COLLOCATION,
            &rerun::Points2D::new(up(&b.xc, &b.zc)).with_radii([0.002]),
        )?;
        let normals: Vec<[f32; 2]> =
            b.nx.iter()
                .zip(&b.nz)
                .map(|(&nx, &nz)| [(0.02 * l * nx) as f32, (-0.02 * l * nz) as f32])
                .collect();
        rec.log(
            NORMALS,
            &rerun::Arrows2D::from_vectors(normals).with_origins(up(&b.xc, &b.zc)),
        )?;
        Ok(())
    }

    fn log_wake(&self, w: &super::Wake) -> anyhow::Result<()> {
        use entity::*;
        let peak = w
            .gamma
            .iter()
            .fold(f64::MIN_POSITIVE, |m, g| m.max(g.abs()));
        let colours = w.gamma.iter().map(|&g| {
            if g >= 0.0 {
                rerun::Color::from_rgb(220, 60, 40)
            } else {
                rerun::Color::from_rgb(40, 90, 220)
            }
        });
        let radii = w
            .gamma
            .iter()
            .map(|g| (0.002 + 0.01 * (g.abs() / peak).sqrt()) as f32);
        self.rec.log(
            WAKE,
            &rerun::Points2D::new(up(&w.x, &w.z))
                .with_colors(colours)
                .with_radii(radii),
        )?;
        Ok(())
    }
}

/// Points (x, z) as Rerun 2D positions with y = -z (Z up on screen).
fn up(x: &[f64], z: &[f64]) -> Vec<[f32; 2]> {
    x.iter()
        .zip(z)
        .map(|(&x, &z)| [x as f32, -z as f32])
        .collect()
}

/// Flow field on the left; in the middle the distributions along the body (pressure jump,
/// skin friction, bending moment); on the right the force coefficients and the recoil.
fn layout() -> Blueprint {
    Blueprint::new(
        Horizontal::new([
            Spatial2DView::new("flow: body and wake (Z up)")
                .with_origin("/flow")
                .into(),
            Vertical::new([
                Spatial2DView::new("pressure jump dp(s) (up)")
                    .with_origin("/distributions")
                    .into(),
                Spatial2DView::new("skin friction E sqrt(s) (up; upper side red, lower blue)")
                    .with_origin("/viscous")
                    .into(),
                BarChartView::new("bending moment M(s)")
                    .with_origin("/beam")
                    .into(),
            ])
            .into(),
            Vertical::new([
                TimeSeriesView::new("force coefficients")
                    .with_origin("/coefficients")
                    .into(),
                TimeSeriesView::new("recoil R_X, R, Theta")
                    .with_origin("/recoil")
                    .into(),
            ])
            .into(),
        ])
        .with_column_shares([2.0, 1.2, 1.0]),
    )
}

impl Sink for RerunSink {
    fn record(&mut self, step: &StepRecord, due: &Due) -> anyhow::Result<()> {
        if self.broken {
            return Ok(());
        }
        if let Err(e) = self.log_step(step, due) {
            eprintln!("warning: Rerun stream failed ({e:#}); the run goes on without it");
            self.broken = true;
        }
        Ok(())
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        if let Err(e) = self.rec.flush_with_timeout(Duration::from_secs(5)) {
            eprintln!("warning: Rerun stream not fully flushed: {e}");
        }
        Ok(())
    }
}
