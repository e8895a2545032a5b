//! The vortex-ring lattice as a [`FlowModel`] (Chapter 4): each trial solves the rings on the
//! body carried by the trial frame with the factored influence matrix, sheds (in the trial
//! only) the row of wake rings that takes the previous trailing-edge strengths, and turns the
//! pressure jump and suction into strip loads along s_X, which the recoil, boundary layer and
//! beam consume as they consume the 2D panels' loads.

use super::loads::{
    ChordwiseLegs, PressureJump, StripLoad, Suction, sheet_velocity, side_edge_suction,
    strip_loads, suction, suction_points,
};
use super::wake::Wake3d;
use super::{FactoredLattice, Lattice, Span, at_span, steady_wake};
use crate::beam::PointLoad;
use crate::body::{Body, BodyGeometry, HydroLoads};
use crate::boundary_layer::body::Sides;
use crate::case::Case;
use crate::flow::kernel::Kernel;
use crate::flow::kernel3d::{RingLattice, Segments};
use crate::flow::loads::side_velocities;
use crate::flow::panel2d::Panels;
use crate::flow::treecode3d;
use crate::flow::{
    FlowModel, Impulse, LayerStrip, RateHistory, Surface, Trial, Truncated, WakeState, all_finite,
};
use crate::kinematics::{BodySamples, Frame};
use crate::recoil::TrialFrame;
use crate::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// The largest core radius of the body's own rings: whatever `wake.core_radius` is, the
/// influence matrix and the bound rings' velocities on the body keep the segment law down to
/// this cut-off (K&P's core "as small as the computer truncation error"), and a finite core
/// smooths only what the wake induces and what is induced on it (spec section 2: a smooth
/// core for wake-body and wake-wake interactions). With one kernel for both, a wake core of
/// swimmer3d-large's panel size (0.02 against strips 0.0067 wide) smoothed the body's own
/// matrix and the run diverged (mean thrust 1.2e6).
pub const BODY_CORE_RADIUS: f64 = 1e-6;

/// What a lattice run is set up with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LatticeOptions {
    /// The kernel of the body's rings on the body.
    pub kernel: Kernel,
    /// The kernel of every interaction with the wake (wake on body, body and wake on wake);
    /// None in checkpoints older than it, which used `kernel` for both.
    #[serde(default)]
    pub wake_kernel: Option<Kernel>,
    pub span: Span,
    pub speed: f64,
    /// The steady problem: horseshoes behind the trailing edge, no shedding.
    pub steady: bool,
    /// Roll the wake up (eq 4.25); false freezes it in the lab where it was shed.
    pub rollup: bool,
    /// Whole wake rows farther than this from the trailing edge are dropped.
    pub d_t: Option<f64>,
    /// Suction fraction a (eq 4.43).
    pub suction_fraction: f64,
    /// The fraction k of the step's travel U dt that the trailing-edge rings' aft leg, the
    /// front of the wake row the step sheds, stands behind the trailing edge ([`Self::te_offset`]);
    /// None in checkpoints older than it, which keep a quarter of the last panel.
    #[serde(default)]
    pub shed_fraction: Option<f64>,
    /// Wake segments from which the wake's velocities are summed by the treecode.
    pub tree_from: usize,
}

/// The lattice and its state between steps: the wake, the ring-strength history (for
/// d Gamma / dt) and the committed lattice (for the field).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LatticeModel {
    options: LatticeOptions,
    dt: f64,
    wake: Wake3d,
    history: RateHistory,
    #[serde(with = "crate::serde_points::points3")]
    bound_nodes: Vec<Vec3>,
    bound: Vec<f64>,
    n_x: usize,
    /// What the wake rows dropped so far carried (their impulse, for the impulse check).
    #[serde(default)]
    truncated: Truncated,
}

impl LatticeOptions {
    /// The kernel of every interaction with the wake.
    pub fn wake_kernel(&self) -> Kernel {
        self.wake_kernel.unwrap_or(self.kernel)
    }

    /// How far behind the trailing edge the trailing-edge rings' aft leg stands at a step
    /// `dt`: k U dt, the 2D panels' lumped-vortex rule for the wake row the step sheds, a ring
    /// U dt long whose front leg stands a quarter of it behind the edge (issue 11's note). A
    /// quarter of the last panel, the thesis' and the spec's choice, is the same only at
    /// U dt = Delta l_X: at other steps it is the row's quarter point only by accident, and the
    /// thrust then moves with dt (`waving3d-ar02` at N_X 60: +2.2% from U dt = l_X / 60 to
    /// l_X / 100, +0.03% with k U dt) and the trailing-edge pressure jump stays large off the
    /// matched step (18% of the peak at U dt = 3 Delta l_X, 8% with k U dt). The steady
    /// problem's horseshoes keep the quarter panel, where the lumped vortex gives the plate's
    /// lift.
    pub fn te_offset(&self, geom: &BodyGeometry, dt: f64) -> f64 {
        match self.shed_fraction {
            Some(k) if !self.steady => k * self.speed * dt,
            _ => 0.25 * geom.dl[geom.n() - 1],
        }
    }
}

/// What every trial of a step shares: the midline and the factored influence matrix.
pub struct LatticeStep {
    samples: BodySamples,
    influence: FactoredLattice,
}

/// The lattice's part of a trial.
#[derive(Clone, Debug)]
pub struct LatticeTrial {
    pub lattice: Lattice,
    /// Ring strengths, ring (i, j) at i N_Y + j.
    pub ring_gamma: Vec<f64>,
    /// Pressure jump at every collocation point.
    pub ring_dp: Vec<f64>,
    /// V_m + V_w - V_b at every collocation point.
    pub slip: Vec<Vec3>,
    /// Force per unit length at each chordwise station over the whole span.
    pub strips: Vec<StripLoad>,
    pub suction: Suction,
}

impl LatticeTrial {
    /// Strip j's chordwise vortex strengths, Gamma_i,j - Gamma_i-1,j.
    pub fn chordwise_strengths(&self, j: usize) -> Vec<f64> {
        let n_y = self.lattice.n_y();
        (0..self.lattice.n_x)
            .map(|i| {
                let ahead = if i > 0 {
                    self.ring_gamma[(i - 1) * n_y + j]
                } else {
                    0.0
                };
                self.ring_gamma[i * n_y + j] - ahead
            })
            .collect()
    }

    /// Strip j as a quasi-2D section for the boundary layer (issue 11): its tangential slip
    /// along the chord and the jump of its chordwise vortex sheet, as a 2D panel's (2.71).
    pub fn strip_side_velocities(&self, geom: &BodyGeometry, j: usize) -> Sides<Vec<f64>> {
        let n_y = self.lattice.n_y();
        let slip_t: Vec<f64> = (0..self.lattice.n_x)
            .map(|i| self.slip[i * n_y + j].dot(&self.lattice.colloc_tangent[i]))
            .collect();
        side_velocities(geom, &slip_t, &self.chordwise_strengths(j))
    }
}

impl LatticeModel {
    pub fn new(options: LatticeOptions, dt: f64) -> Self {
        let n_y = options.span.n();
        LatticeModel {
            options,
            dt,
            wake: Wake3d::new(n_y),
            history: RateHistory::default(),
            bound_nodes: Vec::new(),
            bound: Vec::new(),
            n_x: 0,
            truncated: Truncated::default(),
        }
    }

    /// The lattice of a validated `flow.model = "lattice"` case.
    pub fn from_case(case: &Case, dt: f64) -> Self {
        let panels = Panels::new(case.body.n, case.body.panelling, case.body.l);
        let span = case
            .flow
            .span(&panels)
            .expect("a validated lattice case has flow.n_span and a half span");
        Self::new(
            LatticeOptions {
                kernel: Kernel {
                    radius: case.wake.core_radius.min(BODY_CORE_RADIUS),
                    ..case.kernel()
                },
                wake_kernel: Some(case.kernel()),
                span,
                speed: case.speed(),
                steady: case.is_steady(),
                rollup: case.wake.rollup,
                d_t: case.wake.d_t,
                suction_fraction: case.suction_fraction(),
                shed_fraction: Some(case.wake.k),
                tree_from: case.wake.tree_segments.unwrap_or(treecode3d::TREE_SEGMENTS),
            },
            dt,
        )
    }

    /// The trial's wake as segments: the committed rows with the row shed at this trial,
    /// or for the steady problem the horseshoes' trailing legs (the trailing-edge rings
    /// continued downstream).
    fn wake_segments(&self, lat: &Lattice, gamma: Option<&[f64]>) -> Segments {
        if self.options.steady {
            return match gamma {
                Some(g) => lat.steady_wake().segments(lat.te_gamma(g)),
                None => Segments::default(),
            };
        }
        self.wake.segments(lat.te_nodes())
    }

    /// Solves the lattice at the body's chordwise stations `geom`: ring strengths (4.24),
    /// pressure jump (4.37), strip loads and suction (4.40-4.43).
    pub fn solve(&self, geom: &BodyGeometry, influence: &FactoredLattice) -> LatticeTrial {
        let o = &self.options;
        let (kernel, images) = (&o.kernel, o.span.mirrored);
        let wake_kernel = o.wake_kernel();
        let lat = Lattice::new(geom, &o.span, o.te_offset(geom, self.dt));
        let at = suction_points(&lat, o.suction_fraction);
        let legs = ChordwiseLegs::new(&lat);
        // The wake's velocities at the collocation points, the suction points and the tips'
        // chordwise legs.
        let tips = legs.tips(&lat);
        let targets = [&lat.colloc[..], &at[..], &tips[..]].concat();
        let induced = |wake: &Segments| {
            let mut v = treecode3d::velocities(&wake_kernel, wake, &targets, images, o.tree_from);
            let mut at_suction = v.split_off(lat.colloc.len());
            let at_tips = at_suction.split_off(at.len());
            (v, at_suction, at_tips)
        };
        let (mut wake_vel, mut wake_at, mut wake_tips) = induced(&self.wake_segments(&lat, None));
        let gamma = influence.solve(&lat, &wake_vel);
        if o.steady {
            (wake_vel, wake_at, wake_tips) = induced(&self.wake_segments(&lat, Some(&gamma)));
        }
        let bound = lat.segments(&gamma);
        let v_m = sheet_velocity(
            &lat,
            kernel,
            &gamma,
            &bound.velocities(kernel, &lat.colloc, images),
        );
        let n_y = lat.n_y();
        let slip: Vec<Vec3> = (0..lat.n())
            .map(|k| v_m[k] + wake_vel[k] - lat.colloc_vel[k / n_y])
            .collect();
        let rate = if o.steady {
            vec![0.0; gamma.len()]
        } else {
            self.history.rate(&gamma, self.dt)
        };
        let dp = PressureJump::new(&lat, &gamma, &slip, &rate);
        let on_legs = influence.leg_velocities(&gamma);
        let wake_legs = legs.wake_velocities(&lat, &wake_vel, &wake_tips);
        let edge = side_edge_suction(&lat, &legs, &gamma, &on_legs, &wake_legs);
        let strips = strip_loads(&lat, &dp, &edge);
        let suction = suction(&lat, kernel, &gamma, &bound, &wake_at, o.suction_fraction);
        LatticeTrial {
            lattice: lat,
            ring_gamma: gamma,
            ring_dp: dp.total(),
            slip,
            strips,
            suction,
        }
    }

    /// Factors the influence matrix of the body at its chordwise stations `geom` (any frame
    /// gives the same matrix).
    pub fn factor(&self, geom: &BodyGeometry) -> FactoredLattice {
        let o = &self.options;
        let lat = Lattice::new(geom, &o.span, o.te_offset(geom, self.dt));
        let a = if o.steady {
            lat.steady_influence(&o.kernel)
        } else {
            lat.influence(&o.kernel)
        };
        FactoredLattice::new(a, &lat, &o.kernel)
    }

    /// Accepts a solved lattice: sheds its row, rolls up (or freezes) and truncates the wake,
    /// keeps the strengths' history. The name of a quantity that became non-finite, if any.
    pub fn accept(&mut self, trial: &LatticeTrial) -> Result<(), &'static str> {
        let o = &self.options;
        let lat = &trial.lattice;
        if !o.steady {
            self.history.push(trial.ring_gamma.clone(), self.dt);
            self.wake
                .shed(lat.te_nodes(), lat.te_gamma(&trial.ring_gamma));
            if o.rollup {
                let nodes = self.wake.nodes().to_vec();
                let from_body = lat.segments(&trial.ring_gamma).velocities(
                    &o.wake_kernel(),
                    &nodes,
                    o.span.mirrored,
                );
                // The committed wake: its newest row ends on the trailing edge just shed.
                let (rows, gamma) = self.wake.lattice(None);
                let from_wake = treecode3d::velocities(
                    &o.wake_kernel(),
                    &rows.segments(&gamma),
                    &nodes,
                    o.span.mirrored,
                    o.tree_from,
                );
                let v: Vec<Vec3> = from_body
                    .iter()
                    .zip(&from_wake)
                    .map(|(a, b)| a + b)
                    .collect();
                self.wake.advect(&v, self.dt);
            }
            if let Some(d) = o.d_t {
                let te = lat.te_nodes()[0];
                let (rings, gamma) = self.wake.truncate(te, d);
                let gone = ring_impulse(&rings, &gamma, o.span.mirrored);
                let [x, z, angular] = &mut self.truncated.impulse;
                (*x, *z, *angular) = (
                    *x + gone.linear.x,
                    *z + gone.linear.y,
                    *angular + gone.angular,
                );
            }
            if !all_finite(self.wake.nodes().iter().flat_map(|p| p.iter())) {
                return Err("wake node position");
            }
        }
        self.bound_nodes = lat.rings.nodes.clone();
        self.bound = trial.ring_gamma.clone();
        self.n_x = lat.n_x;
        Ok(())
    }

    /// The trial's wake rings and strengths: the committed rows with the row shed at the
    /// trial, or the steady problem's horseshoe legs.
    fn trial_wake(&self, trial: &LatticeTrial) -> (RingLattice, Vec<f64>) {
        let lat = &trial.lattice;
        if self.options.steady {
            (lat.steady_wake(), lat.te_gamma(&trial.ring_gamma).to_vec())
        } else {
            self.wake.lattice(Some(lat.te_nodes()))
        }
    }

    /// Every committed vortex segment: the body's rings and the wake's.
    fn committed_segments(&self) -> Segments {
        if self.bound.is_empty() {
            return Segments::default();
        }
        let n_y = self.options.span.n();
        let mut s = RingLattice {
            rows: self.n_x,
            cols: n_y,
            nodes: self.bound_nodes.clone(),
        }
        .segments(&self.bound);
        if self.options.steady {
            let w = n_y + 1;
            let te = &self.bound_nodes[self.n_x * w..];
            let ahead = self.bound_nodes[(self.n_x - 1) * w];
            let tangent = (te[0] - ahead).normalize();
            s.append(&steady_wake(te, tangent).segments(&self.bound[(self.n_x - 1) * n_y..]));
        } else {
            let (rows, gamma) = self.wake.lattice(None);
            s.append(&rows.segments(&gamma));
        }
        s
    }
}

/// The vector area of a closed polygon, (1/2) sum x_k ^ x_k+1.
fn vector_area(corners: &[Vec3]) -> Vec3 {
    (0..corners.len())
        .map(|k| 0.5 * corners[k].cross(&corners[(k + 1) % corners.len()]))
        .sum()
}

/// The fluid impulse of vortex rings of strengths `gamma` (rho = 1), mirror images included
/// with `images`: linear I = sum Gamma_k S_k, S_k the ring's vector area ((1/2) int x ^ omega),
/// and the Y-component of the angular impulse (1/3) int x ^ (x ^ omega) about the lab origin,
/// summed leg by leg in closed form.
fn ring_impulse(lattice: &RingLattice, gamma: &[f64], images: bool) -> Impulse {
    let mut linear = Vec3::zeros();
    let mut angular = 0.0;
    for r in 0..lattice.rows {
        for c in 0..lattice.cols {
            let corners = [
                lattice.node(r, c),
                lattice.node(r, c + 1),
                lattice.node(r + 1, c + 1),
                lattice.node(r + 1, c),
            ];
            let g = gamma[r * lattice.cols + c];
            linear += g * vector_area(&corners);
            for k in 0..4 {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                let d = b - a;
                // int_0^1 x ^ (x ^ d) dt along x = a + t d.
                let leg = a * a.dot(&d) + 0.5 * d.norm_squared() * a
                    - 0.5 * a.dot(&d) * d
                    - a.norm_squared() * d;
                angular += g * leg.y / 3.0;
            }
        }
    }
    // The image system doubles the X and Z parts and cancels the Y part of I; the angular
    // impulse's Y-component doubles likewise.
    let f = if images { 2.0 } else { 1.0 };
    Impulse {
        linear: f * Vec2::new(linear.x, linear.z),
        angular: f * angular,
        ..Default::default()
    }
}

impl FlowModel for LatticeModel {
    type Step = LatticeStep;
    type Extra = LatticeTrial;

    fn prepare(&self, _body: &Body, samples: BodySamples) -> LatticeStep {
        let geom = BodyGeometry::in_frame(&samples, &Frame::swimming(self.options.speed));
        LatticeStep {
            influence: self.factor(&geom),
            samples,
        }
    }

    fn trial(&self, body: &Body, step: &LatticeStep, frame: &TrialFrame) -> Trial<LatticeTrial> {
        let geom = BodyGeometry::in_frame(&step.samples, &frame.now);
        let solved = self.solve(&geom, &step.influence);
        let lat = &solved.lattice;
        let n_y = lat.n_y();
        // Each station's convective load acts at its quarter chord, its unsteady load at its
        // midpoint, as a 2D panel's.
        let segments = (0..geom.n())
            .map(|i| {
                let (a, b) = (geom.nodes[i], geom.nodes[i + 1]);
                let strip = solved.strips[i];
                let mut loads = vec![
                    PointLoad {
                        point: geom.vortices[i],
                        s: body.panels.s_at(i, 0.25),
                        force: strip.convective * geom.dl[i],
                    },
                    PointLoad {
                        point: 0.5 * (a + b),
                        s: body.panels.s_at(i, 0.5),
                        force: strip.unsteady * geom.dl[i],
                    },
                ];
                // A tapered planform's side-edge suction, at the legs' midpoints (the
                // collocation point's arc length).
                if lat.span.taper.is_some() {
                    loads.push(PointLoad {
                        point: geom.colloc[i],
                        s: body.panels.s_at(i, 0.75),
                        force: strip.edge * geom.dl[i],
                    });
                }
                loads
            })
            .collect();
        // A tapered strip's layer is as wide as the strip's mean over the body.
        let layer_strips = (0..n_y)
            .map(|j| LayerStrip {
                width: lat.span.halves() * lat.span.dl(j) * lat.span.mean_scale(),
                side_velocity: solved.strip_side_velocities(&geom, j),
            })
            .collect();
        let dp = (0..geom.n())
            .map(|i| lat.normal_load(&solved.strips[i], i))
            .collect();
        Trial {
            hydro: HydroLoads {
                segments,
                nose: solved.suction.force,
            },
            geom,
            sc: body.colloc_s.clone(),
            layer_strips,
            dp,
            gamma: solved.chordwise_strengths(0),
            model: solved,
        }
    }

    fn not_finite(&self, trial: &Trial<LatticeTrial>) -> Option<&'static str> {
        if !all_finite(&trial.model.ring_gamma) {
            return Some("ring circulation");
        }
        (!all_finite(&trial.model.ring_dp)).then_some("pressure jump")
    }

    fn set_step(&mut self, dt: f64) {
        self.dt = dt;
    }

    fn commit(
        &mut self,
        _step: &LatticeStep,
        trial: &Trial<LatticeTrial>,
    ) -> Result<(), &'static str> {
        self.accept(&trial.model)
    }

    /// The wake's ring lattice with the row shed at this trial (the steady problem's
    /// horseshoe legs as one row).
    fn wake(&self, trial: &Trial<LatticeTrial>) -> WakeState {
        let (rings, gamma) = self.trial_wake(&trial.model);
        WakeState {
            pos: rings.nodes.iter().map(|p| Vec2::new(p.x, p.z)).collect(),
            y: rings.nodes.iter().map(|p| p.y).collect(),
            gamma,
            n_span: self.options.span.n(),
            truncated: self.truncated,
            ..Default::default()
        }
    }

    /// The panel corners of the half body (the chordwise nodes at every strip edge), the
    /// collocation points, ring strengths and pressure jump.
    fn surface(&self, trial: &Trial<LatticeTrial>) -> Option<Surface> {
        let m = &trial.model;
        let span = &self.options.span;
        Some(Surface {
            n_span: span.n(),
            nodes: (trial.geom.nodes.iter().enumerate())
                .flat_map(|(i, &p)| {
                    let h = span.node_scale(i);
                    span.y.iter().map(move |&y| at_span(p, y * h))
                })
                .collect(),
            colloc: m.lattice.colloc.clone(),
            gamma: m.ring_gamma.clone(),
            dp: m.ring_dp.clone(),
        })
    }

    /// Bound and wake rings, with the rows truncated so far as they were dropped. A frozen
    /// wake does not move with the flow, so the force that holds it is not the body's: the
    /// impulse carries minus it and its moment as its `flux`, as the 2D panels' (issue 16):
    /// the force the flow exerts on the held rings, the Kutta-Joukowski sum over the wake's
    /// legs of the velocity of every bound and wake segment at their midpoints.
    fn impulse(&self, trial: &Trial<LatticeTrial>) -> Impulse {
        let o = &self.options;
        let lat = &trial.model.lattice;
        let images = o.span.mirrored;
        let body = ring_impulse(&lat.rings, &trial.model.ring_gamma, images);
        let (rings, gamma) = self.trial_wake(&trial.model);
        let wake = ring_impulse(&rings, &gamma, images);
        let [gone_x, gone_z, gone_angular] = self.truncated.impulse;
        let mut impulse = Impulse {
            linear: body.linear + wake.linear + Vec2::new(gone_x, gone_z),
            angular: body.angular + wake.angular + gone_angular,
            ..Default::default()
        };
        if !o.rollup {
            let mut all = lat.segments(&trial.model.ring_gamma);
            let mut free = rings.segments(&gamma);
            all.append(&free);
            // The trailing-edge rings' aft legs lie on the front legs of the row shed at
            // this trial: the vorticity there is their net, the part shed at this step.
            let (te, te_gamma) = (lat.te_nodes(), lat.te_gamma(&trial.model.ring_gamma));
            for (j, &g) in te_gamma.iter().enumerate() {
                free.push(te[j + 1], te[j], g);
            }
            let u = all.velocities(&o.wake_kernel(), &free.midpoints(), images);
            let (force, moment) = free.kutta_joukowski(&u);
            let halves = o.span.halves();
            impulse.flux = -halves * Vec2::new(force.x, force.z);
            impulse.flux_moment = -halves * moment.y;
        }
        impulse
    }

    fn reference_span(&self) -> f64 {
        self.options.span.width()
    }

    /// The velocity in the centre plane Y = 0 at the X-Z points (the body's and the wake's
    /// segments by the treecode past its threshold, with the wake's kernel: the velocity a
    /// wake node there would move with).
    fn induced_velocity(&self, points: &[Vec2]) -> Option<Vec<Vec2>> {
        let segs = self.committed_segments();
        let at: Vec<Vec3> = points.iter().map(|&p| at_span(p, 0.0)).collect();
        let o = &self.options;
        let v = treecode3d::velocities(&o.wake_kernel(), &segs, &at, o.span.mirrored, o.tree_from);
        Some(v.iter().map(|q| Vec2::new(q.x, q.z)).collect())
    }
}

#[cfg(test)]
mod leg_forces;
