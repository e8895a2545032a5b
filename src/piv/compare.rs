//! `undulate piv compare`: the simulated field sampled as the PIV measured it, and the two
//! compared (spec piv.md 3.4-3.6, 4): same grid, same windows, same vorticity stencil, body
//! masked, velocities as the lab (or swimming frame) sees them.

use super::derivatives::{NodeRect, contour_circulation_with_gaps, vorticity};
use super::grid::{Grid, ScalarField, VectorField};
use super::map::{Mapping, Origin};
use super::median::MedianReport;
use super::metrics::{self, Metrics};
use super::phase::phase_average;
use super::vortices::{self, Centre, Matching, Neighbourhood, VortexRecord};
use super::{LengthUnit, PivField, VelocityUnit};
use crate::Vec2;
use crate::field::box_average::window_velocities_on_grid;
use crate::field::{FrameKind, Snapshot};
use anyhow::bail;
use schemars::JsonSchema;
use serde::Serialize;

/// How the comparison is made, apart from the mapping.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Settings {
    /// Lab or swimming frame (the body frame is for tracked PIV only and not offered here).
    pub frame: FrameKind,
    /// Interrogation window, PIV length units (m) [default: twice the grid spacing].
    pub window: Option<f64>,
    /// Region of interest in simulation coordinates (X0, X1, Z0, Z1), l units.
    pub roi: Option<[f64; 4]>,
    /// Nodes closer than this to the body are not compared (l units).
    pub body_margin: f64,
    /// Gamma1/Gamma2 neighbourhood radius in nodes (disc).
    pub gamma_radius: usize,
    pub gamma1_min: f64,
    /// Vortices of the same sign closer than this are matched (l units).
    pub match_d: f64,
    /// Half-width (l units) of the `--fit-offset` search, if asked for.
    pub fit_offset: Option<f64>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            frame: FrameKind::Lab,
            window: None,
            roi: None,
            body_margin: 0.02,
            gamma_radius: 2,
            gamma1_min: vortices::GAMMA1_MIN,
            match_d: 0.1,
            fit_offset: None,
        }
    }
}

/// A vortex of either field, in the comparison frame and in the simulation.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Vortex {
    /// Comparison-frame position (PIV axes, l units from the reference point).
    pub xi: f64,
    pub eta: f64,
    /// Simulation coordinates.
    pub x: f64,
    pub z: f64,
    /// Circulation in undulate's sign (clockwise positive), units of U l: the contour
    /// circulation around the square of half-width gamma_radius + 1 cells about the Gamma1
    /// peak (dropouts on the contour interpolated along it; the Gamma2 region's circulation
    /// where the square leaves the grid).
    pub gamma: f64,
    /// Whether `gamma` is the contour circulation (false: the square left the grid, and
    /// `gamma` is the Gamma2 region's).
    pub contour: bool,
    /// Sum of omega dA over the Gamma2 > 2/pi region (Graftieaux et al.), same sign: smaller,
    /// the region being the rotation-dominated core only.
    pub gamma_core: f64,
    /// Core radius sqrt(area / pi), l units.
    pub core_radius: f64,
    /// Peak counter-clockwise vorticity in the comparison frame.
    pub peak_omega: f64,
    pub gamma1_peak: f64,
}

/// Everything a comparison found; what it serialises to is metrics.json (with the
/// recording and the definitions, [`super::report::MetricsFile`]), the fields on the grid
/// going to fields.csv and the figures instead.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Comparison {
    /// The PIV files (or `FILE#K` frames) averaged into the measured field.
    pub files: Vec<String>,
    pub step: u64,
    /// Simulated time of the step.
    pub t: f64,
    /// Requested simulated time minus the step's (0 when a step was named).
    pub dt_match: f64,
    pub mapping: Mapping,
    pub settings: Settings,
    /// Interrogation window (widths along xi and eta) in the comparison frame (l units).
    pub window: [f64; 2],
    /// Reference point X_ref of the mapping (simulation coordinates).
    pub x_ref: Vec2Json,
    /// Velocity metrics of the simulated against the measured field (lab-frame disturbance
    /// velocity unless settings.frame says otherwise), units of U.
    pub metrics: Metrics,
    /// rms(omega_sim - omega_piv) / rms(omega_piv), same stencil on both, on nodes where
    /// both are valid.
    pub omega_nrmse: f64,
    pub vortices_measured: Vec<Vortex>,
    pub vortices_simulated: Vec<Vortex>,
    pub matching: Matching,
    /// Same-sign spacing along the swimming axis and lateral row spacing of the simulated
    /// vortices (l units; 0 when undefined).
    pub spacing_a: f64,
    pub spacing_b: f64,
    /// Jet angle at the midpoint of the strongest counter-rotating simulated pair, degrees
    /// from the swimming axis (0 when undefined).
    pub jet_angle_deg: f64,
    /// Names of the wake scalars above that are defined.
    pub wake_defined: Vec<&'static str>,
    /// The PIV frame's tail-beat phase (degrees), from --phase-zero or --tail-track.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub piv_phase_deg: Option<f64>,
    /// Outliers the normalized median test removed from the measured frames.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_test: Option<MedianReport>,
    /// Diagnostic only: the model's best translation (the metrics above are at zero offset).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit_offset: Option<OffsetFit>,
    /// The simulation's body length l.
    #[serde(skip)]
    pub l: f64,
    /// The measured field in the comparison frame (units U, l).
    #[serde(skip)]
    pub measured: VectorField,
    #[serde(skip)]
    pub simulated: VectorField,
    /// Nodes compared: valid in the PIV, outside the body margin, inside the ROI.
    #[serde(skip)]
    pub mask: Vec<bool>,
    #[serde(skip)]
    pub omega_measured: ScalarField,
    #[serde(skip)]
    pub omega_simulated: ScalarField,
    /// Body polyline in the comparison frame.
    #[serde(skip)]
    pub body: Vec<(f64, f64)>,
}

/// The `--fit-offset` diagnostic (spec 3.6): where the model, moved by (dx, dz), matches the
/// PIV best; the headline metrics are those at zero offset.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct OffsetFit {
    /// Search half-width in X and Z, l units.
    pub max: f64,
    /// Best translation of the reference point X_ref in simulation coordinates, l units (the
    /// model moved by this matches the PIV best).
    pub dx: f64,
    pub dz: f64,
    /// The relevance index there, and at zero offset.
    pub ri: f64,
    pub ri_at_zero: f64,
    /// Number of samplings of the model the search made.
    pub evaluations: usize,
}

/// A point as JSON {x, z}.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Vec2Json {
    pub x: f64,
    pub z: f64,
}

/// The measured frames are in SI units and on one grid, as a comparison needs them.
pub fn check_frames(fields: &[PivField]) -> anyhow::Result<()> {
    let Some(first) = fields.first() else {
        bail!("no PIV file given")
    };
    for f in fields {
        if f.length != LengthUnit::Metre || f.velocity != VelocityUnit::MetrePerSecond {
            bail!(
                "{}: the field is in {:?} and {:?}; give --px-size (and --frame-dt) to convert to m and m/s",
                f.source.path,
                f.length,
                f.velocity
            );
        }
        if f.x != first.x || f.y != first.y {
            bail!(
                "{}: its grid differs from {}'s; phase averaging needs one grid",
                f.source.path,
                first.source.path
            );
        }
    }
    Ok(())
}

/// Measured frames on one grid averaged node by node over the valid ones: a single frame as
/// it is, several frames with at least min(3, frames) valid samples.
pub fn average(frames: &[VectorField]) -> anyhow::Result<VectorField> {
    match frames {
        [] => bail!("no PIV file given"),
        [one] => Ok(one.clone()),
        _ => {
            let phased: Vec<(f64, &VectorField)> = frames.iter().map(|f| (0.0, f)).collect();
            let bins = phase_average(&phased, 1, 3.min(frames.len()))?;
            Ok(bins.into_iter().next().expect("one bin").mean)
        }
    }
}

/// The model sampled on a PIV grid as the PIV measured it (spec 3.4, 3.6): the grid and its
/// windows in the comparison frame, the window-averaged velocity there (units of U, the
/// chosen frame), and which nodes may be compared.
#[derive(Clone, Debug)]
pub struct ModelOnGrid {
    /// The PIV grid in the comparison frame (l units from the reference point, PIV axes).
    pub grid: Grid,
    /// Window widths along xi and eta (l units).
    pub window: [f64; 2],
    /// Reference point X_ref (simulation coordinates), offset included.
    pub x_ref: Vec2,
    pub q: Vec<Vec2>,
    /// Outside the body margin and inside the ROI.
    pub mask: Vec<bool>,
    /// Body polyline in the comparison frame.
    pub body: Vec<Vec2>,
    /// The model's vortices in the comparison frame, strengths in its handedness.
    sources: Vec<Vec2>,
    strengths: Vec<f64>,
}

impl ModelOnGrid {
    /// Samples step `snap` on the PIV grid `piv` (SI, PIV axes) through `map`, with the
    /// reference point moved by `offset` (simulation coordinates, l units; zero but for
    /// `--fit-offset`).
    pub fn sample(
        snap: &Snapshot,
        piv: &Grid,
        map: &Mapping,
        settings: &Settings,
        offset: Vec2,
    ) -> anyhow::Result<ModelOnGrid> {
        let frame = settings.frame;
        if frame == FrameKind::Body {
            bail!(
                "--frame body: compare in the lab or swimming frame (the body frame needs tracked PIV)"
            );
        }
        if piv.nx() < 3 || piv.ny() < 3 {
            bail!(
                "the PIV grid is {}x{}: at least 3x3 nodes are needed",
                piv.nx(),
                piv.ny()
            );
        }
        let (l, speed) = (snap.case.body.l, snap.case.speed());
        let x_ref = reference_point(snap, map.origin, frame) + offset;
        // The grid and windows in the comparison frame.
        let at = |v: Vec2| map.piv_to_frame(v, l);
        let xi: Vec<f64> = piv
            .x
            .iter()
            .map(|&x| at(Vec2::new(x, map.at[1])).x)
            .collect();
        let eta: Vec<f64> = piv
            .y
            .iter()
            .map(|&y| at(Vec2::new(map.at[0], y)).y)
            .collect();
        let spacing = |c: &[f64]| (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
        // With 50 % overlap (the default) each window spans two grid spacings in each direction.
        let window = settings.window.map_or_else(
            || [2.0 * spacing(&xi), 2.0 * spacing(&eta)],
            |w| [w * l / map.length; 2],
        );
        if !window.iter().all(|w| w.is_finite() && *w > 0.0) {
            bail!("--window: must be a positive length");
        }
        // The model's vortices, carried into the comparison frame.
        let (at_sim, gamma) = snap.vortices(frame);
        let sources: Vec<Vec2> = at_sim.iter().map(|&p| map.sim_to_frame(p, x_ref)).collect();
        let strengths: Vec<f64> = gamma.iter().map(|g| map.handedness() * g).collect();
        let mut q = window_velocities_on_grid(
            &xi,
            &eta,
            Vec2::new(window[0], window[1]) / 2.0,
            &sources,
            &strengths,
        );
        if frame == FrameKind::Swimming {
            // The swimming frame moves at -U along X: the fluid gains +U along e_X.
            let (e_x, _) = map.axes();
            q.iter_mut().for_each(|q| *q += speed * e_x);
        }
        // Which nodes are compared.
        let body: Vec<Vec2> = snap
            .body_outline(frame)
            .iter()
            .map(|&p| map.sim_to_frame(p, x_ref))
            .collect();
        let points = crate::field::grid_points(&xi, &eta);
        let outside = crate::field::distance_to_polyline(&points, &body)
            .into_iter()
            .map(|d| d > settings.body_margin);
        let in_roi = points.iter().map(|&p| {
            let s = map.frame_to_sim(p, x_ref);
            settings
                .roi
                .is_none_or(|[x0, x1, z0, z1]| (x0..=x1).contains(&s.x) && (z0..=z1).contains(&s.y))
        });
        let mask: Vec<bool> = outside.zip(in_roi).map(|(a, b)| a && b).collect();
        Ok(ModelOnGrid {
            grid: Grid { x: xi, y: eta },
            window,
            x_ref,
            q,
            mask,
            body,
            sources,
            strengths,
        })
    }

    /// Counter-clockwise vorticity of the comparison frame averaged over each window: the
    /// enclosed circulation over the window's area (spec 3.2 b, 3.4).
    pub fn window_vorticity(&self) -> Vec<f64> {
        let points = crate::field::grid_points(&self.grid.x, &self.grid.y);
        crate::field::box_average::window_vorticity(
            &points,
            Vec2::new(self.window[0], self.window[1]) / 2.0,
            &self.sources,
            &self.strengths,
        )
    }

    /// The node-by-node mean of samples on one grid (the model averaged over a phase bin,
    /// spec 3.5): a node is compared only where every sample may be; the body and reference
    /// point are the first sample's.
    pub fn mean(samples: &[ModelOnGrid]) -> Option<ModelOnGrid> {
        let first = samples.first()?;
        let n = samples.len() as f64;
        let mut mean = first.clone();
        for k in 0..mean.q.len() {
            mean.q[k] = samples.iter().map(|s| s.q[k]).sum::<Vec2>() / n;
            mean.mask[k] = samples.iter().all(|s| s.mask[k]);
        }
        mean.sources = samples.iter().flat_map(|s| s.sources.clone()).collect();
        mean.strengths = samples
            .iter()
            .flat_map(|s| s.strengths.iter().map(|g| g / n))
            .collect();
        Some(mean)
    }
}

/// Compares the simulated step `snap` with the measured field `piv` (SI units, PIV axes).
pub fn compare(
    snap: &Snapshot,
    piv: &VectorField,
    map: &Mapping,
    settings: &Settings,
    dt_match: f64,
    files: Vec<String>,
) -> anyhow::Result<Comparison> {
    let model = ModelOnGrid::sample(snap, &piv.grid, map, settings, Vec2::zeros())?;
    let mut c = compare_with(snap, piv, &model, map, settings, dt_match, files)?;
    if let Some(max) = settings.fit_offset {
        c.fit_offset = Some(fit_offset(snap, piv, map, settings, max, c.metrics.ri)?);
    }
    Ok(c)
}

/// The measured field in the comparison frame and the model's, on the nodes both may be
/// compared at.
fn comparison_fields(
    piv: &VectorField,
    model: &ModelOnGrid,
    map: &Mapping,
    settings: &Settings,
    speed: f64,
) -> (VectorField, VectorField) {
    let to_lab = settings.frame == FrameKind::Lab;
    let measured_q: Vec<Vec2> = (0..piv.u.len())
        .map(|k| map.piv_velocity(Vec2::new(piv.u[k], piv.v[k]), speed, to_lab))
        .collect();
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let measured = VectorField {
        grid: model.grid.clone(),
        u: measured_q.iter().map(|q| finite(q.x)).collect(),
        v: measured_q.iter().map(|q| finite(q.y)).collect(),
        valid: piv
            .valid
            .iter()
            .zip(&model.mask)
            .map(|(a, b)| *a && *b)
            .collect(),
    };
    let simulated = VectorField {
        grid: model.grid.clone(),
        u: model.q.iter().map(|q| q.x).collect(),
        v: model.q.iter().map(|q| q.y).collect(),
        valid: model.mask.clone(),
    };
    (measured, simulated)
}

/// Compares the model already sampled on the PIV grid (`model`, of step `snap` or averaged
/// over a phase bin of which `snap` is one step) with the measured field `piv`.
pub fn compare_with(
    snap: &Snapshot,
    piv: &VectorField,
    model: &ModelOnGrid,
    map: &Mapping,
    settings: &Settings,
    dt_match: f64,
    files: Vec<String>,
) -> anyhow::Result<Comparison> {
    let frame = settings.frame;
    let (l, speed) = (snap.case.body.l, snap.case.speed());
    let (x_ref, window, body) = (model.x_ref, model.window, &model.body);
    let (measured, simulated) = comparison_fields(piv, model, map, settings, speed);
    let mask = model.mask.clone();
    let metrics = metrics::compare(&measured, &simulated, None, Some(speed))?;
    let (omega_measured, omega_simulated) = (vorticity(&measured), vorticity(&simulated));
    let omega_nrmse = nrmse(&omega_measured, &omega_simulated);
    let nb = Neighbourhood::Disc {
        r: settings.gamma_radius,
    };
    let describe = |f: &VectorField, records: Vec<VortexRecord>| -> Vec<Vortex> {
        records
            .into_iter()
            .map(|r| {
                let (ix, iy) = f.grid.node(r.peak_node);
                let contour = NodeRect::around(&f.grid, ix, iy, settings.gamma_radius + 1)
                    .and_then(|rect| contour_circulation_with_gaps(f, rect, 0.25));
                let s = map.frame_to_sim(Vec2::new(r.centre.x, r.centre.y), x_ref);
                Vortex {
                    xi: r.centre.x,
                    eta: r.centre.y,
                    x: s.x,
                    z: s.y,
                    // Counter-clockwise in the comparison frame's handedness -> clockwise in the simulation's.
                    gamma: -map.handedness() * contour.unwrap_or(r.centre.gamma),
                    contour: contour.is_some(),
                    gamma_core: -map.handedness() * r.centre.gamma,
                    core_radius: r.core_radius,
                    peak_omega: r.peak_omega,
                    gamma1_peak: r.gamma1_peak,
                }
            })
            .collect()
    };
    let vortices_measured = describe(
        &measured,
        vortices::identify(&measured, nb, settings.gamma1_min),
    );
    let vortices_simulated = describe(
        &simulated,
        vortices::identify(&simulated, nb, settings.gamma1_min),
    );
    let centres = |v: &[Vortex]| -> Vec<Centre> {
        v.iter()
            .map(|v| Centre {
                x: v.x,
                y: v.z,
                gamma: v.gamma,
            })
            .collect()
    };
    let mut matching = vortices::match_vortices(
        &centres(&vortices_measured),
        &centres(&vortices_simulated),
        settings.match_d,
    );
    // Like with like: the cores' circulations where either vortex has no contour.
    for p in &mut matching.pairs {
        let (e, s) = (
            &vortices_measured[p.measured],
            &vortices_simulated[p.simulated],
        );
        if !(e.contour && s.contour) {
            p.gamma_ratio = s.gamma_core / e.gamma_core;
        }
    }
    let wake = wake_scalars(&vortices_simulated, snap, frame);
    Ok(Comparison {
        step: snap.step,
        l,
        t: snap.t,
        dt_match,
        mapping: *map,
        settings: settings.clone(),
        window,
        x_ref: Vec2Json {
            x: x_ref.x,
            z: x_ref.y,
        },
        files,
        measured,
        simulated,
        mask,
        omega_measured,
        omega_simulated,
        metrics,
        omega_nrmse,
        vortices_measured,
        vortices_simulated,
        matching,
        spacing_a: wake.a.unwrap_or(0.0),
        spacing_b: wake.b.unwrap_or(0.0),
        jet_angle_deg: wake.jet.unwrap_or(0.0),
        wake_defined: wake.defined(),
        body: body.iter().map(|p| (p.x, p.y)).collect(),
        fit_offset: None,
        median_test: None,
        piv_phase_deg: None,
    })
}

/// The translation of the reference point, within +-max (l units) in X and Z, that maximises
/// the relevance index: a 7 x 7 search, then halving steps about the best point down to an
/// eighth of the grid spacing (spec 3.6, diagnostic only: the headline metrics stay at zero
/// offset).
fn fit_offset(
    snap: &Snapshot,
    piv: &VectorField,
    map: &Mapping,
    settings: &Settings,
    max: f64,
    ri_at_zero: f64,
) -> anyhow::Result<OffsetFit> {
    let speed = snap.case.speed();
    let mut evaluations = 0;
    let mut ri = |d: Vec2| -> anyhow::Result<f64> {
        evaluations += 1;
        let model = ModelOnGrid::sample(snap, &piv.grid, map, settings, d)?;
        let (e, s) = comparison_fields(piv, &model, map, settings, speed);
        let m = metrics::compare(&e, &s, None, Some(speed))?;
        Ok(if m.defined.contains(&"ri") {
            m.ri
        } else {
            f64::NEG_INFINITY
        })
    };
    let mut best = (Vec2::zeros(), ri(Vec2::zeros())?);
    let mut step = max / 3.0;
    for i in -3..=3 {
        for j in -3..=3 {
            let d = Vec2::new(i as f64, j as f64) * step;
            if (i, j) != (0, 0) {
                let r = ri(d)?;
                if r > best.1 {
                    best = (d, r);
                }
            }
        }
    }
    let (l, length) = (snap.case.body.l, map.length);
    let h = piv.grid.max_spacing() * l / length;
    while step > h / 8.0 {
        step /= 2.0;
        let centre = best.0;
        for (i, j) in [
            (-1, -1),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ] {
            let d = centre + Vec2::new(i as f64, j as f64) * step;
            if d.x.abs() <= max && d.y.abs() <= max {
                let r = ri(d)?;
                if r > best.1 {
                    best = (d, r);
                }
            }
        }
    }
    Ok(OffsetFit {
        max,
        dx: best.0.x,
        dz: best.0.y,
        ri: best.1,
        ri_at_zero,
        evaluations,
    })
}

/// X_ref of the mapping at the step, in `frame` (spec 3.6).
fn reference_point(snap: &Snapshot, origin: Origin, frame: FrameKind) -> Vec2 {
    let body = snap.body_outline(frame);
    match origin {
        Origin::Nose => body[0],
        Origin::Tail => body[body.len() - 1],
        Origin::MeanNose => {
            let r = snap.recoil.clone().unwrap_or_default();
            let lab = Vec2::new(-snap.case.speed() * snap.t + r.r_x, 0.0);
            match frame {
                FrameKind::Lab => lab,
                _ => lab + Vec2::new(snap.case.speed() * snap.t, 0.0),
            }
        }
    }
}

/// rms(b - a) / rms(a) over nodes where both are valid (0 when undefined).
fn nrmse(a: &ScalarField, b: &ScalarField) -> f64 {
    let (mut d2, mut a2) = (0.0, 0.0);
    for k in 0..a.values.len() {
        if a.valid[k] && b.valid[k] {
            d2 += (b.values[k] - a.values[k]).powi(2);
            a2 += a.values[k].powi(2);
        }
    }
    if a2 > 0.0 { (d2 / a2).sqrt() } else { 0.0 }
}

/// Wake spacings and jet angle of the simulated vortices (spec 4.4).
struct Wake {
    a: Option<f64>,
    b: Option<f64>,
    jet: Option<f64>,
}

impl Wake {
    fn defined(&self) -> Vec<&'static str> {
        [
            ("spacing_a", self.a),
            ("spacing_b", self.b),
            ("jet_angle_deg", self.jet),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|_| n))
        .collect()
    }
}

/// Spacings along the wake's axis (+X, downstream) and the jet angle at the midpoint of the
/// strongest vortex and its nearest opposite-sign neighbour, measured from +X.
fn wake_scalars(found: &[Vortex], snap: &Snapshot, frame: FrameKind) -> Wake {
    let centres: Vec<Centre> = found
        .iter()
        .map(|v| Centre {
            x: v.x,
            y: v.z,
            gamma: v.gamma,
        })
        .collect();
    let axis = [1.0, 0.0];
    let strongest = centres
        .iter()
        .max_by(|a, b| a.gamma.abs().total_cmp(&b.gamma.abs()));
    let partner = strongest.and_then(|s| {
        centres
            .iter()
            .filter(|c| c.gamma * s.gamma < 0.0)
            .min_by(|a, b| ((a.x - s.x).hypot(a.y - s.y)).total_cmp(&(b.x - s.x).hypot(b.y - s.y)))
    });
    let jet = strongest.zip(partner).and_then(|(a, b)| {
        vortices::jet_angle(a, b, axis, |x, z| {
            let q = snap.velocity(
                &[Vec2::new(x, z)],
                frame,
                crate::field::Sampling::LambOseen { radius: 0.02 },
            )[0];
            Some([q.x, q.y])
        })
    });
    Wake {
        a: vortices::longitudinal_spacing(&centres, axis),
        b: vortices::lateral_spacing(&centres, axis),
        jet: jet.map(f64::to_degrees),
    }
}
