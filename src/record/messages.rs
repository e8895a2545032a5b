//! Message types, one per topic. Everything is non-dimensional (l = 1, U = 1, rho = 1 unless
//! the case says otherwise). Flat numeric arrays only, no optional fields (Foxglove's rules).
//! The fields only a 3D body has are left out when empty (zero), so that a 2D message is what
//! it was before the lattice: readers take a missing one as empty (zero).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Body pose at one step: nodes, collocation points, normals and body velocity (topic /body).
///
/// A 3D body (the vortex-ring lattice, `n_span` > 0) gives every field over its half body
/// Y >= 0, row-major with the chordwise station outer and the span station inner: the node
/// fields (`s`, `x`, `y`, `z`) at the (n_chord + 1) x (n_span + 1) panel corners, node (i, j)
/// at index i (n_span + 1) + j, and the collocation fields (`xc`, `yc`, `zc`, `sc`, `nx`, `nz`,
/// `u`, `w`) at the n_chord x n_span ring centres, ring (i, j) at i n_span + j. The first span
/// station (j = 0) is the centre plane Y = 0: its nodes are the 2D body's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Body")]
pub struct Body {
    /// Step number, 1 for the first solved step.
    pub step: u64,
    /// Simulated time t (non-dimensional, l/U units).
    pub t: f64,
    /// Arc length of each panel node from the nose (N + 1 values).
    pub s: Vec<f64>,
    /// Lab-frame X of each node (swimming direction is -X).
    pub x: Vec<f64>,
    /// Lab-frame Z (lateral) of each node.
    pub z: Vec<f64>,
    /// Lab-frame X of each collocation point (N values, three-quarter chord of each panel).
    pub xc: Vec<f64>,
    /// Lab-frame Z of each collocation point.
    pub zc: Vec<f64>,
    /// Arc length of each collocation point.
    pub sc: Vec<f64>,
    /// X component of the unit normal at each collocation point (upper side, +Z for a plate).
    pub nx: Vec<f64>,
    /// Z component of the unit normal at each collocation point.
    pub nz: Vec<f64>,
    /// Body velocity in X at each collocation point.
    pub u: Vec<f64>,
    /// Body velocity in Z at each collocation point.
    pub w: Vec<f64>,
    /// 3D: lab-frame Y (span) of each node; empty in 2D.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub y: Vec<f64>,
    /// 3D: lab-frame Y of each collocation point (its strip's centre); empty in 2D.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub yc: Vec<f64>,
    /// 3D: number of chordwise rings N_X (panels along s_X); 0 in 2D.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub n_chord: u64,
    /// 3D: number of spanwise strips N_Y on the half body; 0 in 2D.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub n_span: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// Every `k`-th value from `from` (one span station's values of a row-major 3D field).
fn every(v: &[f64], from: usize, k: usize) -> Vec<f64> {
    v.iter().skip(from).step_by(k).copied().collect()
}

impl Body {
    /// The chordwise section in the centre plane: the body itself in 2D, the first span
    /// station (j = 0) of a 3D lattice, as a 2D body message (what the X-Z views draw).
    pub fn section(&self) -> Body {
        if self.n_span == 0 {
            return self.clone();
        }
        let (nodes, colloc) = (self.n_span as usize + 1, self.n_span as usize);
        Body {
            step: self.step,
            t: self.t,
            s: every(&self.s, 0, nodes),
            x: every(&self.x, 0, nodes),
            z: every(&self.z, 0, nodes),
            xc: every(&self.xc, 0, colloc),
            zc: every(&self.zc, 0, colloc),
            sc: every(&self.sc, 0, colloc),
            nx: every(&self.nx, 0, colloc),
            nz: every(&self.nz, 0, colloc),
            u: every(&self.u, 0, colloc),
            w: every(&self.w, 0, colloc),
            ..Default::default()
        }
    }
}

/// Free wake vortices at one step, oldest first (topic /wake).
///
/// A 3D wake (`n_span` > 0) is a lattice of vortex rings on the half span Y >= 0: `x`, `y`,
/// `z` are its (n_rows + 1) x (n_span + 1) nodes row-major (node row r, span station j at
/// r (n_span + 1) + j), row 0 the trailing-edge rings' aft leg and the rows going downstream
/// (newest first); `gamma` the n_rows x n_span ring strengths, ring (r, j) between node rows r
/// and r + 1 at r n_span + j.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Wake")]
pub struct Wake {
    pub step: u64,
    pub t: f64,
    /// Lab-frame X of each free vortex (3D: of each ring node).
    pub x: Vec<f64>,
    /// Lab-frame Z of each free vortex (3D: of each ring node).
    pub z: Vec<f64>,
    /// Circulation of each free vortex, positive clockwise (eq 2.4) (3D: of each ring).
    pub gamma: Vec<f64>,
    /// Total wake circulation (equal and opposite to the bound circulation, Kelvin); 3D: the
    /// sum of the centre strip's ring strengths (j = 0).
    pub circulation: f64,
    /// 3D: lab-frame Y of each ring node; empty in 2D.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub y: Vec<f64>,
    /// 3D: number of ring rows shed and kept; 0 in 2D.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub n_rows: u64,
    /// 3D: number of rings per row (the half body's strips); 0 in 2D.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub n_span: u64,
    /// With truncation (`wake.D_T`): the circulation of the vortices dropped so far (Kelvin:
    /// bound + `circulation` + this = 0); 0 and left out without.
    #[serde(default, skip_serializing_if = "is_nought")]
    pub truncated_circulation: f64,
    /// With truncation: the fluid impulse in X and Z and the angular impulse the dropped
    /// vortices carried when dropped, which `/loads` `*_impulse` keep counting (so that a drop
    /// is no force); 0 and left out without.
    #[serde(default, skip_serializing_if = "is_nought")]
    pub truncated_impulse_x: f64,
    #[serde(default, skip_serializing_if = "is_nought")]
    pub truncated_impulse_z: f64,
    #[serde(default, skip_serializing_if = "is_nought")]
    pub truncated_angular_impulse: f64,
    /// With amalgamation (`wake.D_A`): the angular impulse the merges have removed so far
    /// (a merge keeps the circulation and the fluid impulse, not the angular impulse), which
    /// `/loads` `moment_impulse` keeps counting; 0 and left out without.
    #[serde(default, skip_serializing_if = "is_nought")]
    pub amalgamated_angular_impulse: f64,
}

fn is_nought(x: &f64) -> bool {
    *x == 0.0
}

impl Wake {
    /// The wake seen in the centre plane: itself in 2D; of a 3D wake, each ring row's aft
    /// node in Y = 0 with the strength of its centre strip's ring (what the X-Z views draw).
    pub fn section(&self) -> Wake {
        if self.n_span == 0 {
            return self.clone();
        }
        let nodes = self.n_span as usize + 1;
        Wake {
            step: self.step,
            t: self.t,
            x: every(&self.x, nodes, nodes),
            z: every(&self.z, nodes, nodes),
            gamma: every(&self.gamma, 0, self.n_span as usize),
            circulation: self.circulation,
            ..Default::default()
        }
    }
}

/// Pressure jump, bound strengths and integrated forces at one step (topic /loads).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Loads")]
pub struct Loads {
    pub step: u64,
    pub t: f64,
    /// Arc length of each collocation point (3D: of each chordwise strip's).
    pub sc: Vec<f64>,
    /// Pressure jump dp = P(lower) - P(upper) at each collocation point, on rho U^2 (eq 2.47).
    /// 3D: the strip distribution along s_X, the pressure jump integrated over the whole span,
    /// 2 sum_j dP_ij Delta l_Yj (the normal force per unit length, on rho U^2 l).
    pub dp: Vec<f64>,
    /// Bound vortex strengths Gamma_j, positive clockwise (3D: the centre strip's chordwise
    /// vortex strengths, Gamma_i0 - Gamma_i-1,0).
    pub gamma: Vec<f64>,
    /// Total hydrodynamic force in +Z (pressure jump plus suction), per unit span (eq 2.48).
    pub lift: f64,
    /// Total hydrodynamic force in -X (pressure jump plus suction), per unit span (eq 2.49).
    pub thrust: f64,
    /// X component of the skin friction (positive: drag, opposing the swimming in -X); 0
    /// without a boundary layer.
    pub drag_x: f64,
    /// Z component of the skin friction.
    pub drag_z: f64,
    /// Magnitude of the leading-edge suction force (eq 2.74).
    pub suction: f64,
    /// Moment of the hydrodynamic forces (skin friction and its couple included) about the
    /// body frame's origin (-Ut + R_X, R), the mean nose position carried by the recoil
    /// translation (without recoil: (-Ut, 0) as in eq 3.9); Y-component of r ^ F with
    /// r = (X, Z) relative to it.
    pub moment: f64,
    /// Lift coefficient lift / (0.5 rho U^2 l).
    pub cl: f64,
    /// Thrust coefficient thrust / (0.5 rho U^2 l).
    pub ct: f64,
    /// Rate of change of the body's X momentum, integral of m_b X'' ds.
    pub inertia_x: f64,
    /// Rate of change of the body's Z momentum, integral of m_b Z'' ds.
    pub inertia_z: f64,
    /// Rate of change of the body's angular momentum about the same point as `moment`,
    /// integral of (X - X_0) ^ m_b X'' ds plus the sections' own m_b dH_2/dt (6.24b).
    pub inertia_moment: f64,
    /// The momentum check of `thrust`: the force in -X from the rate of change of the fluid
    /// impulse of all vorticity, bound and free, F = -dI/dt with I = rho sum Gamma (-Z, X)
    /// (second-order backward differences; from rest at the first step). Independent of the
    /// pressure jump; the elongated-body model adds its tail momentum flux (eq 1.7).
    pub thrust_impulse: f64,
    /// The same in +Z, the check of `lift`.
    pub lift_impulse: f64,
    /// The moment from the rate of change of the angular impulse -rho/2 sum Gamma |X|^2, about
    /// the same point as `moment`: the check of `moment` without the skin friction.
    pub moment_impulse: f64,
    /// Rate of work done by the body on the fluid in the frame swimming at U in -X (Garrick's
    /// input power, thrust U plus the energy left in the wake per unit time): -sum of each
    /// load dotted with the body's velocity relative to that frame where it acts (pressure
    /// jump, suction, skin friction and its couples).
    pub power: f64,
    /// 3D: lab-frame X force on each chordwise strip over the whole span (pressure jump, the
    /// strip's load per unit length times Delta l_X); with the suction (along minus the first
    /// panel's tangent) the strips sum to `-thrust`. Empty in 2D.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fx: Vec<f64>,
    /// 3D: lab-frame Z force on each chordwise strip; with the suction they sum to `lift`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fz: Vec<f64>,
    /// 3D: pressure jump dP at each ring's collocation point on the half body, row-major as
    /// `/body` xc (ring (i, j) at i n_span + j), on rho U^2. Empty in 2D.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ring_dp: Vec<f64>,
    /// 3D: strength of each bound vortex ring, positive clockwise seen from +Y, row-major as
    /// `ring_dp`. Empty in 2D.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ring_gamma: Vec<f64>,
    /// With a boundary layer: the skin friction's part of `moment` (its forces' moment about
    /// the same point and its couples), so that `moment - drag_moment` is what
    /// `moment_impulse` checks; 0 and left out without.
    #[serde(default, skip_serializing_if = "is_nought")]
    pub drag_moment: f64,
}

/// The recoil correction at one step (topic /recoil, Section 3.3).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Recoil")]
pub struct Recoil {
    pub step: u64,
    pub t: f64,
    /// Streamwise recoil translation R_X (Section 5.6; 0 unless `recoil.streamwise`; in a
    /// free run, whose frame stands still, the body frame origin's whole X).
    pub r_x: f64,
    /// dR_X/dt: the change of swimming speed (eq 3.17).
    pub r_x_dot: f64,
    /// Lateral recoil translation R (eq 3.13b).
    pub r_z: f64,
    /// Recoil rotation Theta of the body frame about its origin, radians (eq 3.13).
    pub theta: f64,
    /// dR/dt by second-order backward differences (eq 3.17).
    pub r_z_dot: f64,
    /// dTheta/dt (eq 3.17).
    pub theta_dot: f64,
    /// X-force residual: hydrodynamic force (skin friction included) minus the body's rate
    /// of change of momentum (eq 5.47a; balanced only by the full recoil).
    pub residual_x: f64,
    /// Z-force residual, hydrodynamic minus inertial (eq 3.8), after solving.
    pub residual_z: f64,
    /// Moment residual about the frame origin (-Ut + R_X, R), hydrodynamic (suction included) minus
    /// inertial (eq 3.10).
    pub residual_moment: f64,
    /// Newton/Broyden iterations this step (0 when inactive).
    pub iterations: u64,
    /// Residual evaluations (panel solves) this step, finite differences included.
    pub evaluations: u64,
    /// Whether the recoil was solved this step (t >= t_r and recoil enabled).
    pub active: bool,
}

/// Skin friction from the boundary layer on both sides at one step (topic /drag, Chapter 5);
/// written from the step after the layer starts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Drag")]
pub struct Drag {
    pub step: u64,
    pub t: f64,
    /// Arc length of each boundary-layer station (s_0 to the tail).
    pub s: Vec<f64>,
    /// Drag per unit length D+ on the upper (+normal) side, on rho U^2 (eq 5.22).
    pub upper: Vec<f64>,
    /// Drag per unit length D- on the lower side.
    pub lower: Vec<f64>,
    /// Wall shear E(zeta = 0) on the upper side, boundary-layer units (eq 5.14b);
    /// E sqrt(s / l) is c_f sqrt(Re_s) / 2 (eq 5.45).
    pub e_upper: Vec<f64>,
    /// Wall shear on the lower side.
    pub e_lower: Vec<f64>,
    /// Outer velocity on U relative to the body on the upper side at each station (2.71).
    pub edge_upper: Vec<f64>,
    /// Outer velocity on the lower side.
    pub edge_lower: Vec<f64>,
    /// Total skin friction along the body, integral of D+ + D- over 0 <= s <= l (quasi-steady
    /// Blasius ahead of s_0), per unit span.
    pub total: f64,
    /// Drag coefficient total / (0.5 rho U^2 l).
    pub cd: f64,
    /// Whether any station on either side has backflow (reversed outer velocity, negative
    /// wall shear or reversed flow across the layer).
    pub backflow: bool,
    /// Backflow at each station on the upper side.
    pub backflow_upper: Vec<bool>,
    /// Backflow at each station on the lower side.
    pub backflow_lower: Vec<bool>,
}

/// The body's internal mechanics at one step (topic /beam, Chapter 6), at the panel nodes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Beam")]
pub struct Beam {
    pub step: u64,
    pub t: f64,
    /// Beam equations: "large" (6.15), "small" (6.17) or "small-rotary" (6.49).
    pub model: String,
    /// Arc length of each node.
    pub s: Vec<f64>,
    /// Bending moment M(s) on rho U^2 l^2 per unit span, Y-component of r ^ F (the sense of
    /// `/loads` moment): dM/ds = F + m_b dH_2/dt - C (6.15c).
    pub m: Vec<f64>,
    /// Internal force normal to the body, F (6.15a; small models: its Z component).
    pub f: Vec<f64>,
    /// Internal force along the body, G (6.15b; small models: its X component).
    pub g: Vec<f64>,
    /// Curvature of the midline, anticlockwise turning of the tangent per unit length.
    pub kappa: Vec<f64>,
    /// Mechanical power per unit length M dkappa/dt.
    pub power: Vec<f64>,
    /// Integral of the power along the body.
    pub power_total: f64,
    /// M at the tail (zero when the recoil balances the body: the free-end condition).
    pub tail_m: f64,
    /// F at the tail.
    pub tail_f: f64,
    /// G at the tail.
    pub tail_g: f64,
}

/// Free swimming at one step (topic /swim, only when `motion.free`; see `free_swimming`).
/// Speeds in the case's units (those of `motion.U`, the reference speed), lengths on the
/// body length's units, time on theirs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Swim")]
pub struct Swim {
    pub step: u64,
    pub t: f64,
    /// Current forward speed U(t) in -X: minus the X velocity of the body frame's origin
    /// (the mean nose position), from the streamwise equation of motion.
    pub speed: f64,
    /// Distance travelled in -X since t = 0 by the body frame's origin.
    pub distance: f64,
    /// Rate of work done by the body on the fluid (as `/loads` power, relative to the frame
    /// moving with the body's current forward velocity (-U(t), 0)).
    pub power: f64,
    /// Cost of transport over the last full period: the work done on the fluid over it,
    /// divided by the body's mass M_b and by the distance travelled over it (energy per unit
    /// mass per unit distance, on U^2 / l); 0 before one period.
    pub cost_of_transport: f64,
    /// Strouhal number f A / U over the last full period: f the tail-beat frequency, A the
    /// peak-to-peak lateral excursion of the tail relative to the body frame's origin
    /// (Z_tail - R), U the mean speed over that period; 0 before one period.
    pub strouhal: f64,
    /// Mean forward speed over the last full period (distance over it / T); 0 before one
    /// period: the self-propelled speed once it has settled.
    pub mean_speed: f64,
    /// Peak-to-peak tail excursion A over the last full period; 0 before one period.
    pub tail_amplitude: f64,
}

/// A message's floating-point fields: name, values (a scalar as a one-element slice) and
/// whether it is an array.
pub type FloatFields<'a> = Vec<(&'static str, &'a [f64], bool)>;

/// Every floating-point field of a message by name: what the runner checks before anything
/// is written (a non-finite value would be written as `null`).
pub trait Floats {
    fn floats(&self) -> FloatFields<'_>;
}

macro_rules! floats {
    ($t:ty; $($scalar:ident),*; $($array:ident),*) => {
        impl Floats for $t {
            fn floats(&self) -> FloatFields<'_> {
                vec![
                    $((stringify!($scalar), std::slice::from_ref(&self.$scalar), false),)*
                    $((stringify!($array), self.$array.as_slice(), true),)*
                ]
            }
        }
    };
}

floats!(Body; t; s, x, z, xc, zc, sc, nx, nz, u, w, y, yc);
floats!(Wake; t, circulation, truncated_circulation, truncated_impulse_x, truncated_impulse_z, truncated_angular_impulse, amalgamated_angular_impulse; x, z, gamma, y);
floats!(Loads; t, lift, thrust, drag_x, drag_z, suction, moment, cl, ct, inertia_x, inertia_z, inertia_moment, thrust_impulse, lift_impulse, moment_impulse, power, drag_moment; sc, dp, gamma, fx, fz, ring_dp, ring_gamma);
floats!(Recoil; t, r_x, r_x_dot, r_z, theta, r_z_dot, theta_dot, residual_x, residual_z, residual_moment; );
floats!(Drag; t, total, cd; s, upper, lower, e_upper, e_lower, edge_upper, edge_lower);
floats!(Beam; t, power_total, tail_m, tail_f, tail_g; s, m, f, g, kappa, power);
floats!(Swim; t, speed, distance, power, cost_of_transport, strouhal, mean_speed, tail_amplitude; );

/// Everything the solver says about one step; sinks pick what they write.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepRecord {
    pub body: Body,
    pub wake: Wake,
    pub loads: Loads,
    pub recoil: Recoil,
    /// Present once the boundary layer exerts drag.
    pub drag: Option<Drag>,
    /// Present when the case has a beam.
    pub beam: Option<Beam>,
    /// Present when the body swims freely (`motion.free`).
    pub swim: Option<Swim>,
    /// The fluid impulse of the step's flow (not a topic yet): the momentum check of the
    /// loads, F = -dI/dt.
    pub impulse: crate::flow::Impulse,
}

impl StepRecord {
    pub fn step(&self) -> u64 {
        self.loads.step
    }
    pub fn t(&self) -> f64 {
        self.loads.t
    }
}
