//! The Rerun sink: the same step records as the MCAP sink, as a Rerun stream to a viewer it
//! spawns, to a gRPC address, or to a .rrd file, with a blueprint that lays the views out.
//!
//! Rerun's 2D views draw y downwards; the flow view logs y = -Z so that Z points up on
//! screen. A 3D body's flow view holds its centre plane, and a 3D view its vortex-ring
//! lattice: the body's panels and the wake's rings, each coloured by its strength.
//! Distributions along the body (dp, skin friction, M) are bar charts over s, time series are
//! logged as they are; each plot holds one unit. The blueprint has only the views
//! the case has; at the end of the run it is sent again with the time-series axes set to the
//! range of the run without its outliers (the impulsive start's spike).

use super::{Due, Sink, StepRecord, TopicId};
use crate::case::Case;
use crate::plot::chart::robust_axis;
use anyhow::Context;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial2DView,
    Spatial3DView, TimeSeriesView, Vertical,
};
use std::collections::BTreeMap;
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
    /// 3D: the body's panels as closed line strips, each coloured by its ring's strength.
    pub const LATTICE_BODY: &str = "lattice/body";
    /// 3D: the wake's vortex rings likewise.
    pub const LATTICE_WAKE: &str = "lattice/wake";
    /// Pressure jump dp(s) at the collocation points, a bar chart over s.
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
    /// Component of the wake points holding each vortex's circulation.
    pub const GAMMA: &str = "gamma";
    /// Drag coefficient: total skin friction / (0.5 rho U^2 l).
    pub const CD: &str = "coefficients/cd";
    /// Bending moment M(s) at the nodes, a bar chart over s, when the case has a beam.
    pub const BENDING_MOMENT: &str = "beam/m";
    /// Mechanical power along the body, integrated (its own unit, its own plot).
    pub const POWER: &str = "mechanics/power";
}

/// The optional views: those a case has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Views {
    /// Recoil is on: the recoil plots.
    pub recoil: bool,
    /// A boundary layer: the skin-friction charts and cd.
    pub drag: bool,
    /// A beam: the bending moment and the mechanical power.
    pub beam: bool,
    /// A 3D body (the vortex-ring lattice): the lattice view.
    pub lattice: bool,
}

impl Views {
    /// The views of `case`.
    pub fn of_case(case: &Case) -> Self {
        Views {
            recoil: case.recoil.enabled,
            drag: case.boundary_layer.is_some(),
            beam: case.beam.is_some(),
            lattice: case.flow.model == crate::case::FlowKind::Lattice,
        }
    }
}

/// Streams step records to Rerun. Its errors are returned; the run puts a live viewer behind
/// a `Detached` sink, which turns them into one warning and runs on without it.
pub struct RerunSink {
    rec: rerun::RecordingStream,
    views: Views,
    /// Every value logged to each time-series entity, for the axis ranges of the final
    /// blueprint.
    series: BTreeMap<&'static str, Vec<f64>>,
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

    /// The sink of a run, with the run's blueprint (the views `views` says the case has).
    pub fn new(target: &Target, case_name: &str, views: Views) -> anyhow::Result<Self> {
        let rec = Self::stream_with_layout(target, case_name, layout(views))?;
        Ok(RerunSink {
            rec,
            views,
            series: BTreeMap::new(),
        })
    }

    /// Logs a scalar of a time series and keeps it for the axis range.
    fn scalar(&mut self, path: &'static str, value: f64) -> anyhow::Result<()> {
        self.series.entry(path).or_default().push(value);
        self.rec.log(path, &rerun::Scalars::new([value]))?;
        Ok(())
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

    fn log_step(&mut self, r: &StepRecord, due: &Due) -> anyhow::Result<()> {
        use entity::*;
        self.rec.set_time_sequence("step", r.step() as i64);
        self.rec.set_duration_secs("sim_time", r.t());
        let b = &r.body;
        let l = b.s.last().copied().unwrap_or(1.0);
        if due.get(TopicId::Body) {
            self.log_body(&b.section(), l)?;
            if b.n_span > 0 {
                let gamma = &r.loads.ring_gamma;
                self.log_rings(LATTICE_BODY, [&b.x, &b.y, &b.z], b.n_span, gamma)?;
            }
        }
        if due.get(TopicId::Wake) {
            let w = &r.wake;
            self.log_wake(&w.section())?;
            if w.n_span > 0 {
                self.log_rings(LATTICE_WAKE, [&w.x, &w.y, &w.z], w.n_span, &w.gamma)?;
            }
        }
        if due.get(TopicId::Loads) {
            let ld = &r.loads;
            self.rec.log(PRESSURE_JUMP, &bars(&ld.sc, &ld.dp))?;
            self.scalar(CL, ld.cl)?;
            self.scalar(CT, ld.ct)?;
        }
        if due.get(TopicId::Recoil) {
            self.scalar(RECOIL_R, r.recoil.r_z)?;
            self.scalar(RECOIL_THETA, r.recoil.theta)?;
            self.scalar(RECOIL_RX, r.recoil.r_x)?;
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
                self.rec
                    .log(path, &bars(&d.s, &reduced(e)).with_color(colour))?;
            }
            self.scalar(CD, d.cd)?;
        }
        if let Some(beam) = r.beam.as_ref().filter(|_| due.get(TopicId::Beam)) {
            self.rec.log(BENDING_MOMENT, &bars(&beam.s, &beam.m))?;
            self.scalar(POWER, beam.power_total)?;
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
        // Short, thin and light: the body line stays visible under them.
        let normals: Vec<[f32; 2]> =
            b.nx.iter()
                .zip(&b.nz)
                .map(|(&nx, &nz)| [(0.008 * l * nx) as f32, (-0.008 * l * nz) as f32])
                .collect();
        rec.log(
            NORMALS,
            &rerun::Arrows2D::from_vectors(normals)
                .with_origins(up(&b.xc, &b.zc))
                .with_radii([0.0004])
                .with_colors([rerun::Color::from_rgb(150, 150, 150)]),
        )?;
        Ok(())
    }

    /// A ring lattice ([`rings`]) at `path`, each ring carrying its Gamma.
    fn log_rings(
        &self,
        path: &str,
        nodes: [&[f64]; 3],
        cols: u64,
        gamma: &[f64],
    ) -> anyhow::Result<()> {
        self.rec.log(
            path,
            &[
                &rings(nodes, cols, gamma) as &dyn rerun::AsComponents,
                &gamma_values(gamma),
            ],
        )?;
        Ok(())
    }

    fn log_wake(&self, w: &super::Wake) -> anyhow::Result<()> {
        use entity::*;
        let peak = peak(&w.gamma);
        let colours = w.gamma.iter().map(|&g| sign_colour(g));
        let radii = w
            .gamma
            .iter()
            .map(|g| (0.002 + 0.01 * (g.abs() / peak).sqrt()) as f32);
        self.rec.log(
            WAKE,
            &[
                &rerun::Points2D::new(up(&w.x, &w.z))
                    .with_colors(colours)
                    .with_radii(radii) as &dyn rerun::AsComponents,
                &gamma_values(&w.gamma),
            ],
        )?;
        Ok(())
    }
}

/// The largest |Gamma| (a tiny positive number for none).
fn peak(gamma: &[f64]) -> f64 {
    gamma.iter().fold(f64::MIN_POSITIVE, |m, g| m.max(g.abs()))
}

/// Red for positive (clockwise) circulation, blue for negative.
fn sign_colour(g: f64) -> rerun::Color {
    if g >= 0.0 {
        rerun::Color::from_rgb(220, 60, 40)
    } else {
        rerun::Color::from_rgb(40, 90, 220)
    }
}

/// Gamma as a component of the logged elements: hovering one shows its strength.
fn gamma_values(gamma: &[f64]) -> rerun::AnyValues {
    rerun::AnyValues::default().with_component_from_data(
        entity::GAMMA,
        std::sync::Arc::new(rerun::external::arrow::array::Float64Array::from(
            gamma.to_vec(),
        )),
    )
}

/// The rings of a row-major lattice of `cols` rings a row (nodes x, y, z in rows of
/// cols + 1, ring (r, c) on nodes (r, c), (r, c + 1), (r + 1, c + 1), (r + 1, c)) as closed
/// line strips, each coloured by the sign of its strength, fading to grey as it weakens.
fn rings([x, y, z]: [&[f64]; 3], cols: u64, gamma: &[f64]) -> rerun::LineStrips3D {
    let cols = cols as usize;
    let node = |r: usize, c: usize| {
        let k = r * (cols + 1) + c;
        [x[k] as f32, y[k] as f32, z[k] as f32]
    };
    let strips = (0..gamma.len()).map(|k| {
        let (r, c) = (k / cols, k % cols);
        let corners = [
            node(r, c),
            node(r, c + 1),
            node(r + 1, c + 1),
            node(r + 1, c),
        ];
        [corners[0], corners[1], corners[2], corners[3], corners[0]]
    });
    let peak = peak(gamma);
    let colours = gamma.iter().map(|&g| {
        let f = (g.abs() / peak).sqrt() as f32;
        let [r, gr, b, _] = sign_colour(g).to_array();
        let mix = |c: u8| (200.0 + f * (c as f32 - 200.0)) as u8;
        rerun::Color::from_rgb(mix(r), mix(gr), mix(b))
    });
    rerun::LineStrips3D::new(strips)
        .with_colors(colours)
        .with_radii([0.002])
}

/// Points (x, z) as Rerun 2D positions with y = -z (Z up on screen).
fn up(x: &[f64], z: &[f64]) -> Vec<[f32; 2]> {
    x.iter()
        .zip(z)
        .map(|(&x, &z)| [x as f32, -z as f32])
        .collect()
}

/// A distribution along the body as a bar chart over s: one bar a station, as wide as the
/// body it stands for.
fn bars(s: &[f64], v: &[f64]) -> rerun::BarChart {
    let n = s.len();
    let widths = (0..n).map(|k| {
        let (a, b) = (s[k.saturating_sub(1)], s[(k + 1).min(n - 1)]);
        (0.5 * (b - a)) as f32
    });
    rerun::BarChart::new(v).with_abscissa(s).with_widths(widths)
}

/// A time-series view of `entities`.
fn series_view(name: &str, entities: &[&str]) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_origin("/")
        .with_contents(entities.iter().map(|e| format!("/{e}")))
        .into()
}

/// Blueprint path of a view.
fn view_path(view: &ContainerLike) -> Option<String> {
    match view {
        ContainerLike::View(v) => Some(v.blueprint_path().to_string()),
        _ => None,
    }
}

/// The time-series views: name and entities, those of `views` only; one unit a view.
fn series_views(views: Views) -> Vec<(&'static str, Vec<&'static str>)> {
    use entity::*;
    let mut out = vec![("force coefficients cl, ct (-)", vec![CL, CT])];
    if views.drag {
        out.push(("drag coefficient cd (-)", vec![CD]));
    }
    if views.beam {
        out.push(("mechanical power (rho U^3 l)", vec![POWER]));
    }
    if views.recoil {
        out.push(("recoil R_X, R (l)", vec![RECOIL_RX, RECOIL_R]));
        out.push(("recoil Theta (rad)", vec![RECOIL_THETA]));
    }
    out
}

/// Blueprint paths of time-series views and their y range.
type Ranges = Vec<(String, (f64, f64))>;

/// Flow field on the left; in the middle the distributions along the body (pressure jump,
/// and the skin friction and bending moment when the case has them) as bar charts over s; on
/// the right the time series, one unit a plot. With `ranges` (by view name), the blueprint
/// paths of the time-series views that have one, with their range.
fn layout_with_axes(views: Views, ranges: &BTreeMap<String, (f64, f64)>) -> (Blueprint, Ranges) {
    use entity::*;
    let bar = |name: &str, entity: &str| -> ContainerLike {
        BarChartView::new(name)
            .with_origin(format!("/{entity}"))
            .into()
    };
    let mut distributions = vec![bar("pressure jump dp(s) (rho U^2)", PRESSURE_JUMP)];
    if views.drag {
        distributions.push(bar(
            "skin friction E sqrt(s/l), upper side (-)",
            FRICTION_UPPER,
        ));
        distributions.push(bar(
            "skin friction E sqrt(s/l), lower side (-)",
            FRICTION_LOWER,
        ));
    }
    if views.beam {
        distributions.push(bar("bending moment M(s) (rho U^2 l^2)", BENDING_MOMENT));
    }
    let series: Vec<ContainerLike> = series_views(views)
        .into_iter()
        .map(|(name, entities)| series_view(name, &entities))
        .collect();
    let axes = series_views(views)
        .iter()
        .zip(&series)
        .filter_map(|((name, _), view)| Some((view_path(view)?, *ranges.get(*name)?)))
        .collect();
    let flow: ContainerLike =
        Spatial2DView::new("flow: body and wake (Z up; hover a vortex for Gamma)")
            .with_origin("/flow")
            .into();
    let flow = if views.lattice {
        let lattice = Spatial3DView::new(
            "lattice: body panels and wake rings coloured by Gamma (red clockwise)",
        )
        .with_origin("/lattice")
        .into();
        Vertical::new([flow, lattice]).into()
    } else {
        flow
    };
    let blueprint = Blueprint::new(
        Horizontal::new([
            flow,
            Vertical::new(distributions).into(),
            Vertical::new(series).into(),
        ])
        .with_column_shares([2.0, 1.2, 1.0]),
    );
    (blueprint, axes)
}

/// The layout of a case with the views `views`, without axis ranges.
fn layout(views: Views) -> Blueprint {
    layout_with_axes(views, &BTreeMap::new()).0
}

/// Sends `blueprint` to `rec` as active and default, with the y-axis range of each view in
/// `axes` (blueprint path, range). The SDK's `TimeSeriesView` cannot set its axis, so the
/// blueprint is rendered into memory and the views' `ScalarAxis` properties are added to it
/// under the same blueprint store before it is sent.
fn send_with_axes(
    rec: &rerun::RecordingStream,
    blueprint: &Blueprint,
    axes: &[(String, (f64, f64))],
) -> anyhow::Result<()> {
    use rerun::external::re_log_types::LogMsg;
    use rerun::external::re_sdk_types::blueprint::archetypes::ScalarAxis;
    let activation = BlueprintActivation {
        make_active: true,
        make_default: true,
    };
    let (tmp, storage) = rerun::RecordingStreamBuilder::new("undulate").memory()?;
    blueprint.send(&tmp, activation)?;
    tmp.flush_blocking()?;
    let mut msgs = storage.take();
    let Some(LogMsg::BlueprintActivationCommand(cmd)) = msgs
        .iter()
        .position(|m| matches!(m, LogMsg::BlueprintActivationCommand(_)))
        .map(|i| msgs.remove(i))
    else {
        anyhow::bail!("the blueprint has no activation command");
    };
    let id = cmd.blueprint_id.clone();
    msgs.retain(|m| m.store_id() == &id);
    let (props, prop_storage) = rerun::RecordingStreamBuilder::new("undulate")
        .recording_id(id.recording_id().clone())
        .blueprint()
        .memory()?;
    props.set_time_sequence("blueprint", 0);
    for (path, (lo, hi)) in axes {
        props.log(
            format!("{path}/ScalarAxis"),
            &ScalarAxis::new().with_range([*lo, *hi]),
        )?;
    }
    props.flush_blocking()?;
    msgs.extend(
        prop_storage
            .take()
            .into_iter()
            .filter(|m| matches!(m, LogMsg::ArrowMsg(..)))
            .map(|mut m| {
                m.set_store_id(id.clone());
                m
            }),
    );
    rec.send_blueprint(msgs, cmd);
    Ok(())
}

impl RerunSink {
    /// The run's blueprint again, its time-series axes set to the range of the values logged
    /// after the start-up ([`robust_axis`]), so that the impulsive spike does not set it.
    fn send_final_layout(&self) -> anyhow::Result<()> {
        let ranges = series_views(self.views)
            .into_iter()
            .filter_map(|(name, entities)| {
                let series: Vec<&[f64]> = entities
                    .iter()
                    .filter_map(|e| self.series.get(e))
                    .map(Vec::as_slice)
                    .collect();
                (!series.is_empty()).then(|| (name.to_string(), robust_axis(&series)))
            })
            .collect();
        let (blueprint, axes) = layout_with_axes(self.views, &ranges);
        send_with_axes(&self.rec, &blueprint, &axes)
    }
}

impl Sink for RerunSink {
    fn record(&mut self, step: &StepRecord, due: &Due) -> anyhow::Result<()> {
        self.log_step(step, due)
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        self.send_final_layout()
            .context("sending the final layout")?;
        self.rec
            .flush_with_timeout(Duration::from_secs(5))
            .context("the Rerun stream was not fully flushed")
    }
}
