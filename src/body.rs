//! The body: its prescribed midline, its discretisation into segments (panels), its mass per
//! length, section depth and rotational inertia (eqs 3.1, 6.6, 6.33), its geometry at one
//! instant, and the one list of discrete loads along it ([`BodyLoads`]) that the recoil
//! residual, the recorded totals and the beam all read.
//!
//! Every flow model sees the body through this module; none of it knows which model runs.

use crate::Vec2;
use crate::beam::{BeamLoads, PointLoad};
use crate::case::Case;
use crate::flow::panel2d::{Panelling, Panels};
use crate::kinematics::{BodySamples, Frame, Midline, PointMotion};

/// The body of a case: midline and segments with their mass and depth.
pub struct Body {
    pub midline: Box<dyn Midline>,
    /// Node arc lengths of the N segments.
    pub panels: Panels,
    /// Material points sampled every step ([`Panels::sample_points`]).
    pub sample_s: Vec<f64>,
    /// Arc lengths of the collocation points (three-quarter chords).
    pub colloc_s: Vec<f64>,
    /// Mass of each segment, m_b at its midpoint times its length.
    pub segment_mass: Vec<f64>,
    /// Depth l_Z = m_b of each segment's cross-section (eq 6.6), m_b per unit span (a 3D
    /// body's mass per length over its local span).
    pub depth: Vec<f64>,
    pub length: f64,
}

impl Body {
    /// The body of a validated case: `n` segments in the case's panelling.
    pub fn new(case: &Case) -> Self {
        Self::with_panels(case, case.body.n, case.body.panelling)
    }

    fn with_panels(case: &Case, n: usize, panelling: Panelling) -> Self {
        let panels = Panels::new(n, panelling, case.body.l);
        let per_length: Vec<f64> = (0..panels.n())
            .map(|j| case.mass_per_length(panels.s_at(j, 0.5)))
            .collect();
        let segment_mass = (0..panels.n())
            .map(|j| per_length[j] * panels.ds(j))
            .collect();
        let depth = (0..panels.n())
            .map(|j| per_length[j] / case.span_at(panels.s_at(j, 0.5)))
            .collect();
        Body {
            midline: case.midline(),
            colloc_s: panels.s_colloc(),
            sample_s: panels.sample_points(),
            panels,
            segment_mass,
            depth,
            length: case.body.l,
        }
    }

    pub fn n(&self) -> usize {
        self.panels.n()
    }

    /// The midline at this step's material points.
    pub fn samples(&self, t: f64) -> BodySamples {
        BodySamples::new(self.midline.as_ref(), self.sample_s.clone(), t)
    }

    /// Body inertia: integrals of m_b X'' and (X - X_0) ^ m_b X'' by the midpoint rule on the
    /// segments (eqs 3.8, 3.10), and the rate of change of the sections' own angular
    /// momentum, m_b (l_Z^2 / 12) times the segment's angular acceleration (6.33, 6.45;
    /// negative in the sense of [`wedge`]).
    pub fn inertia(&self, geom: &BodyGeometry, origin: Vec2) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (j, (p, &dm)) in geom.midpoints.iter().zip(&self.segment_mass).enumerate() {
            out[0] += dm * p.acc.x;
            out[1] += dm * p.acc.y;
            out[2] += dm * wedge(p.pos - origin, p.acc) - self.section_spin(geom, j);
        }
        out
    }

    /// Rate of change of segment j's sections' angular momentum about their centres,
    /// anticlockwise: m_j (l_Z^2 / 12) d^2 phi / dt^2.
    pub fn section_spin(&self, geom: &BodyGeometry, j: usize) -> f64 {
        self.segment_mass[j] * self.depth[j].powi(2) / 12.0 * geom.panel_angular_acceleration(j)
    }
}

/// The vector turned a quarter anticlockwise in the X-Z plane, (x, z) -> (-z, x).
pub fn quarter_turn(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// Y-component of the 2D cross product r ^ F in the X-Z plane (eq 3.9).
pub fn wedge(r: Vec2, f: Vec2) -> f64 {
    r.y * f.x - r.x * f.y
}

/// The body at one instant: straight segments between the nodes, a point at each quarter
/// chord (the lumped vortex of the panel method) and at each three-quarter chord (the
/// collocation point, Section 2.2).
#[derive(Clone, Debug)]
pub struct BodyGeometry {
    pub nodes: Vec<Vec2>,
    pub vortices: Vec<Vec2>,
    pub colloc: Vec<Vec2>,
    /// Unit tangent of each chord.
    pub tangent: Vec<Vec2>,
    /// Unit normal, the tangent turned a quarter anticlockwise (+Z for a plate along +X).
    pub normal: Vec<Vec2>,
    /// The midline's unit tangent and normal at each collocation point: those of the second
    /// half-chord, segment midpoint to node j + 1, which a parabola through the node, the
    /// midpoint and the next node has exactly at the three-quarter point. The chord's own
    /// direction is the midline's at the panel's midpoint, an O(Delta l kappa) error at the
    /// collocation point that made the pressure thrust of a curved body converge at first
    /// order (issue 16).
    pub colloc_tangent: Vec<Vec2>,
    pub colloc_normal: Vec<Vec2>,
    /// The midline's unit normal at each vortex point, the first half-chord's (node j to the
    /// segment midpoint).
    pub vortex_normal: Vec<Vec2>,
    /// Segment lengths (Delta l)_j.
    pub dl: Vec<f64>,
    /// Body velocity at the collocation points.
    pub colloc_vel: Vec<Vec2>,
    /// Motion of the segment midpoints (for the body's inertia).
    pub midpoints: Vec<PointMotion>,
    /// Motion of the nodes (for the segments' rotation).
    pub node_motion: Vec<PointMotion>,
}

impl BodyGeometry {
    /// Geometry of the body carried by `frame` (eqs 2.18-2.19).
    pub fn in_frame(samples: &BodySamples, frame: &Frame) -> Self {
        Self::new(&samples.in_frame(frame))
    }

    /// Angle of segment j's chord anticlockwise from +X and its rate, from the motion of its
    /// end nodes (curvature and its rate for the beam).
    pub fn panel_angle(&self, j: usize) -> (f64, f64) {
        let (a, b) = (self.node_motion[j], self.node_motion[j + 1]);
        let (d, dv) = (b.pos - a.pos, b.vel - a.vel);
        (d.y.atan2(d.x), (d.x * dv.y - d.y * dv.x) / d.norm_squared())
    }

    /// Angular acceleration of segment j's chord, d^2 phi/dt^2 with phi its angle
    /// anticlockwise from +X, from the motion of its end nodes (6.45).
    pub fn panel_angular_acceleration(&self, j: usize) -> f64 {
        let (a, b) = (self.node_motion[j], self.node_motion[j + 1]);
        let (d, dv, da) = (b.pos - a.pos, b.vel - a.vel, b.acc - a.acc);
        let cross = |p: Vec2, q: Vec2| p.x * q.y - p.y * q.x;
        let d2 = d.norm_squared();
        cross(d, da) / d2 - 2.0 * d.dot(&dv) * cross(d, dv) / (d2 * d2)
    }

    /// Geometry from the lab-frame motion of [`Panels::sample_points`].
    pub fn new(lab: &[PointMotion]) -> Self {
        let n = (lab.len() - 1) / 3;
        let nodes: Vec<Vec2> = lab[..=n].iter().map(|p| p.pos).collect();
        let mut g = BodyGeometry {
            vortices: Vec::with_capacity(n),
            colloc: Vec::with_capacity(n),
            tangent: Vec::with_capacity(n),
            normal: Vec::with_capacity(n),
            colloc_tangent: Vec::with_capacity(n),
            colloc_normal: Vec::with_capacity(n),
            vortex_normal: Vec::with_capacity(n),
            dl: Vec::with_capacity(n),
            colloc_vel: lab[n + 1..=2 * n].iter().map(|p| p.vel).collect(),
            midpoints: lab[2 * n + 1..].to_vec(),
            node_motion: lab[..=n].to_vec(),
            nodes,
        };
        for j in 0..n {
            let (a, b) = (g.nodes[j], g.nodes[j + 1]);
            let chord = b - a;
            let len = chord.norm();
            let tau = chord / len;
            g.vortices.push(a + 0.25 * chord);
            g.colloc.push(a + 0.75 * chord);
            g.tangent.push(tau);
            g.normal.push(quarter_turn(tau));
            let mid = g.midpoints[j].pos;
            let second_half = (b - mid).normalize();
            g.colloc_tangent.push(second_half);
            g.colloc_normal.push(quarter_turn(second_half));
            g.vortex_normal.push(quarter_turn((mid - a).normalize()));
            g.dl.push(len);
        }
        g
    }

    pub fn n(&self) -> usize {
        self.dl.len()
    }

    pub fn trailing_edge(&self) -> Vec2 {
        self.nodes[self.n()]
    }
}

/// Skin friction on each segment (Section 5.3, eq 5.22): the drag force along the tangent,
/// (D+ + D-) integrated over the segment, and the couple of the two sides' drag about the
/// centreline, (D+ - D-) l_Z / 2 integrated over the segment (Y-component, as [`wedge`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Friction {
    pub drag: Vec<f64>,
    pub couple: Vec<f64>,
}

impl Friction {
    /// The friction of a strip `width` wide, from its friction per unit span.
    pub fn times(self, width: f64) -> Self {
        let scale = |v: Vec<f64>| v.into_iter().map(|x| x * width).collect();
        Friction {
            drag: scale(self.drag),
            couple: scale(self.couple),
        }
    }

    /// The sum of two strips' friction on the same segments.
    pub fn plus(self, other: &Friction) -> Self {
        let add = |a: Vec<f64>, b: &[f64]| a.into_iter().zip(b).map(|(x, y)| x + y).collect();
        Friction {
            drag: add(self.drag, &other.drag),
            couple: add(self.couple, &other.couple),
        }
    }
}

/// What a flow model says acts on the body: the hydrodynamic point loads on each segment
/// (one or more, the first where the skin friction is added), and a point load exactly at
/// the nose (the leading-edge suction).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HydroLoads {
    pub segments: Vec<Vec<PointLoad>>,
    pub nose: Vec2,
}

/// Forces and moment on the body in the lab frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Forces {
    /// Total hydrodynamic force (flow model's loads and skin friction).
    pub force: Vec2,
    /// The nose load (the leading-edge suction).
    pub suction: Vec2,
    /// Skin-friction force vector (zero without a boundary layer).
    pub drag: Vec2,
    /// Moment about the frame origin, Y-component of sum r ^ F (eq 3.9), friction couples
    /// included.
    pub moment: f64,
    /// The skin friction's part of `moment`: its forces' moment and its couples.
    pub drag_moment: f64,
}

/// The one list of discrete loads on the body at a trial: each segment's hydrodynamic load
/// (the flow model's, with the skin friction along the tangent at the same point), the nose
/// load and the friction couples. Totals, recoil residuals and the beam all sum these.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodyLoads {
    /// The load exactly at the nose (the suction).
    pub nose: Vec2,
    pub friction: Option<Friction>,
    /// Point of action and arc length of each segment's loads; the friction folded into the
    /// first.
    pub segments: Vec<Vec<PointLoad>>,
}

impl BodyLoads {
    /// The model's loads with the skin friction along each segment's tangent, at the point
    /// of its first load.
    pub fn new(hydro: &HydroLoads, friction: Option<Friction>, geom: &BodyGeometry) -> Self {
        let mut segments = hydro.segments.clone();
        if let Some(f) = &friction {
            for (j, loads) in segments.iter_mut().enumerate() {
                loads[0].force += f.drag[j] * geom.tangent[j];
            }
        }
        BodyLoads {
            nose: hydro.nose,
            friction,
            segments,
        }
    }

    /// Sums the segment loads, the nose load (eqs 2.48-2.49, 3.9) and the friction couples
    /// about `origin`.
    pub fn forces(&self, geom: &BodyGeometry, origin: Vec2) -> Forces {
        let nose = self.nose;
        let mut f = Forces {
            force: nose,
            suction: nose,
            drag: Vec2::zeros(),
            moment: wedge(geom.nodes[0] - origin, nose),
            drag_moment: 0.0,
        };
        for p in self.segments.iter().flatten() {
            f.force += p.force;
            f.moment += wedge(p.point - origin, p.force);
        }
        if let Some(fr) = &self.friction {
            for j in 0..geom.n() {
                let drag = fr.drag[j] * geom.tangent[j];
                f.drag += drag;
                f.moment += fr.couple[j];
                f.drag_moment += wedge(self.segments[j][0].point - origin, drag) + fr.couple[j];
            }
        }
        f
    }

    /// Rate of work done by the body on the fluid in the frame swimming with velocity
    /// `swimming` (the power of the undulation and recoil, P = T U + the wake's energy rate,
    /// Garrick's input power): minus the power of every load with the body's velocity
    /// relative to that frame where it acts (linear between the segment's nodes, exact for a
    /// straight segment), the nose load with the nose's, and each friction couple C (sense of
    /// [`wedge`], a turn from Z to X) with the segment's rate of turning from X to Z, phi':
    /// the couple's power on the body is -C phi'.
    pub fn power(&self, body: &Body, geom: &BodyGeometry, swimming: Vec2) -> f64 {
        let velocity = |j: usize, s: f64| {
            let f = (s - body.panels.s[j]) / body.panels.ds(j);
            (1.0 - f) * geom.node_motion[j].vel + f * geom.node_motion[j + 1].vel - swimming
        };
        let on_body: f64 = self
            .segments
            .iter()
            .enumerate()
            .flat_map(|(j, loads)| loads.iter().map(move |p| (j, p)))
            .map(|(j, p)| p.force.dot(&velocity(j, p.s)))
            .sum::<f64>()
            + self.nose.dot(&(geom.node_motion[0].vel - swimming))
            - self.friction.as_ref().map_or(0.0, |f| {
                (0..geom.n())
                    .map(|j| f.couple[j] * geom.panel_angle(j).1)
                    .sum()
            });
        -on_body
    }

    /// The loads on the beam: exactly these segment loads, the inertia, the nose load and the
    /// couples the recoil conditions sum (so the tail values are minus the recoil residuals).
    pub fn beam_loads(&self, body: &Body, geom: &BodyGeometry) -> BeamLoads {
        let mut out = BeamLoads {
            nodes: geom.nodes.clone(),
            s: body.panels.s.clone(),
            nose: self.nose,
            ..Default::default()
        };
        for (j, loads) in self.segments.iter().enumerate() {
            let mid = geom.midpoints[j];
            let mut on_segment = loads.clone();
            on_segment.push(PointLoad {
                point: mid.pos,
                s: body.panels.s_at(j, 0.5),
                force: -body.segment_mass[j] * mid.acc,
            });
            out.loads.push(on_segment);
            // m_b dH_2/dt in the sense of `wedge` is minus the anticlockwise spin.
            let spin = -body.section_spin(geom, j);
            out.spin.push(spin);
            out.couples
                .push(self.friction.as_ref().map_or(0.0, |f| f.couple[j]) - spin);
        }
        out
    }
}
