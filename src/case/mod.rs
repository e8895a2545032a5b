//! Case files: every parameter of a run, named as in the thesis, loaded from TOML (a built-in
//! case or a file), overridden with `key=value` pairs and validated with one-line errors.

mod builtin;

pub use builtin::{BUILTIN, builtin};

use crate::beam::BeamModel;
use crate::boundary_layer::body::BoundaryLayerSection;
use crate::clock::Clock;
use crate::flow::kernel::{CoreModel, Kernel};
use crate::flow::lattice3d::planform::{Outline, Taper};
use crate::flow::lattice3d::{Span, SpanPanelling};
use crate::flow::panel2d::{Panelling, Panels};
use crate::kinematics::{
    Chopra, Envelope, Midline, PitchHeave, Surge, Translation, TravellingWave,
};
use crate::record::{Schedule, TopicId};
use crate::spline::Spline;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;

/// A bad case: which field, what is wrong. Reported on one line, exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CaseError(pub String);

fn bad(field: &str, value: impl std::fmt::Display, allowed: &str) -> CaseError {
    CaseError(format!("{field} = {value}: must be {allowed}"))
}

/// A complete run description.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub body: BodySection,
    pub motion: Motion,
    pub time: TimeSection,
    #[serde(default)]
    pub wake: WakeSection,
    #[serde(default)]
    pub suction: SuctionSection,
    #[serde(default)]
    pub recoil: RecoilSection,
    /// The laminar boundary layer on both sides (Chapter 5); absent: no skin friction.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub boundary_layer: Option<BoundaryLayerSection>,
    /// The beam model of the body's internal mechanics (Chapter 6); absent: none.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub beam: Option<BeamSection>,
    /// The hydrodynamic model.
    #[serde(default)]
    pub flow: FlowSection,
    /// How often each topic is written.
    #[serde(default)]
    pub output: OutputSection,
}

/// Which hydrodynamic model runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlowKind {
    /// The 2D lumped-vortex panel method with its free wake (Chapter 2).
    #[default]
    Panels,
    /// Lighthill's large-amplitude elongated-body theory (1971, eq 1.7).
    ElongatedBody,
    /// The 3D vortex-ring lattice on the half body with images in Y = 0 (Chapter 4): the
    /// body's N chordwise panels times `flow.n_span` strips of the half span.
    Lattice,
}

/// The `[flow]` section.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FlowSection {
    /// `panels` (default) or `elongated-body`.
    #[serde(default)]
    pub model: FlowKind,
    /// Section depth d(s) of the body, for the elongated-body model's virtual mass
    /// m = pi rho d^2 / 4; linear between the points.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub depth: Option<DepthTable>,
    /// The lattice's strips on the half span, N_Y (`lattice` only).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub n_span: Option<usize>,
    /// Aspect ratio AR = span^2 / area = 2 l_Y / l of the rectangular planform (`lattice`
    /// only).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub aspect_ratio: Option<f64>,
    /// A tapered planform instead of the rectangle: points [s, l_Y] of the half span along
    /// the body, linear between them, covering 0 to body.l (`lattice` only, instead of
    /// `aspect_ratio`). The strip edges are fixed fractions of the local half span.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub span_outline: Option<Vec<[f64; 2]>>,
    /// Spanwise panelling: `uniform` (default), `cosine` or `sine` (`lattice` only).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub panelling_y: Option<SpanPanelling>,
}

/// Depth d at arc lengths s covering [0, l].
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DepthTable {
    pub s: Vec<f64>,
    pub d: Vec<f64>,
}

impl FlowSection {
    /// The section depth at arc length `s`, linear between the table's points.
    pub fn depth_at(&self, s: f64) -> Result<f64, CaseError> {
        let Some(t) = &self.depth else {
            return Err(CaseError(
                "flow.depth: the elongated-body model needs the section depth, \
                 e.g. depth = { s = [0.0, 1.0], d = [0.0, 0.1] }"
                    .into(),
            ));
        };
        let k = t.s.partition_point(|&x| x <= s).clamp(1, t.s.len() - 1);
        let f = (s - t.s[k - 1]) / (t.s[k] - t.s[k - 1]);
        Ok(t.d[k - 1] + f * (t.d[k] - t.d[k - 1]))
    }

    /// The lattice's span on the body's `panels`: N_Y strips of the half span l_Y = AR l / 2,
    /// or of the tabulated outline's local half span.
    pub fn span(&self, panels: &Panels) -> Option<Span> {
        let n = self.n_span?;
        let panelling = self.panelling_y.unwrap_or(SpanPanelling::Uniform);
        if let Some(outline) = self.outline() {
            return Some(Span::half(n, panelling, 1.0).with_taper(Taper::new(outline, panels)));
        }
        let l = panels.s[panels.n()];
        Some(Span::half(n, panelling, 0.5 * self.aspect_ratio? * l))
    }

    /// The tabulated half span l_Y(s), if given.
    pub fn outline(&self) -> Option<Outline> {
        self.span_outline.as_ref().map(|points| Outline {
            s: points.iter().map(|p| p[0]).collect(),
            l_y: points.iter().map(|p| p[1]).collect(),
        })
    }

    /// The outline's points: at least two, s strictly increasing and covering the body,
    /// every half span in (0, 500 l] (a positive span everywhere, AR below 1000).
    fn validate_outline(points: &[[f64; 2]], l: f64) -> Result<(), CaseError> {
        let field = "flow.span_outline";
        let shown = format!("{points:?}");
        if points.len() < 2 || points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad(field, shown, "at least two finite points [s, l_Y]"));
        }
        if !points.windows(2).all(|w| w[1][0] > w[0][0]) {
            return Err(bad(field, shown, "points with strictly increasing s"));
        }
        if points[0][0] > 0.0 || points[points.len() - 1][0] < l {
            return Err(bad(
                field,
                shown,
                "points whose s cover the body, 0 to body.l",
            ));
        }
        match points.iter().find(|p| !(p[1] > 0.0 && p[1] <= 500.0 * l)) {
            Some(p) => Err(bad(
                field,
                shown,
                &format!(
                    "a half span l_Y in (0, 500 body.l] everywhere (it is {} at s = {}): \
                     the strips are fractions of it",
                    p[1], p[0]
                ),
            )),
            None => Ok(()),
        }
    }

    /// The lattice's keys: required with `lattice`, refused with the other models.
    fn validate_span(&self, l: f64) -> Result<(), CaseError> {
        if self.model != FlowKind::Lattice {
            let given = [
                ("flow.n_span", self.n_span.is_some()),
                ("flow.aspect_ratio", self.aspect_ratio.is_some()),
                ("flow.span_outline", self.span_outline.is_some()),
                ("flow.panelling_y", self.panelling_y.is_some()),
            ];
            return match given.iter().find(|(_, g)| *g) {
                Some((field, _)) => Err(CaseError(format!(
                    "{field}: only flow.model = \"lattice\" has a span"
                ))),
                None => Ok(()),
            };
        }
        match self.n_span {
            Some(n) if (1..=2000).contains(&n) => {}
            Some(n) => return Err(bad("flow.n_span", n, "an integer in [1, 2000]")),
            None => {
                return Err(CaseError(
                    "flow.n_span: the lattice needs the number of strips on the half span, \
                     an integer in [1, 2000]"
                        .into(),
                ));
            }
        }
        match (self.aspect_ratio, &self.span_outline) {
            (Some(_), Some(_)) => Err(CaseError(
                "flow.span_outline: give the rectangle's flow.aspect_ratio or the tapered \
                 outline, not both"
                    .into(),
            )),
            (None, Some(points)) => Self::validate_outline(points, l),
            (Some(ar), None) if ar.is_finite() && (1e-3..=1e3).contains(&ar) => Ok(()),
            (Some(ar), None) => Err(bad("flow.aspect_ratio", Num(ar), "in [0.001, 1000]")),
            (None, None) => Err(CaseError(
                "flow.aspect_ratio: the lattice needs the aspect ratio 2 l_Y / l, in \
                 [0.001, 1000], or a tapered flow.span_outline"
                    .into(),
            )),
        }
    }

    fn validate(&self, l: f64) -> Result<(), CaseError> {
        self.validate_span(l)?;
        let Some(t) = &self.depth else {
            return match self.model {
                FlowKind::ElongatedBody => self.depth_at(0.0).map(|_| ()),
                FlowKind::Panels | FlowKind::Lattice => Ok(()),
            };
        };
        if self.model != FlowKind::ElongatedBody {
            return Err(CaseError(
                "flow.depth: only flow.model = \"elongated-body\" uses the section depth".into(),
            ));
        }
        let ok = t.s.len() >= 2
            && t.d.len() == t.s.len()
            && t.s.windows(2).all(|w| w[1] > w[0])
            && t.s.iter().chain(&t.d).all(|v| v.is_finite())
            && t.d.iter().all(|&d| d >= 0.0);
        if !ok {
            return Err(bad(
                "flow.depth",
                format!("s = {:?}, d = {:?}", t.s, t.d),
                "at least two strictly increasing s with as many finite d >= 0",
            ));
        }
        if t.s[0] > 0.0 || t.s[t.s.len() - 1] < l {
            return Err(bad(
                "flow.depth.s",
                format!("{:?}", t.s),
                "points covering the body, 0 to body.l",
            ));
        }
        Ok(())
    }
}

/// The `[output]` section: write each topic every n-th step (1: every step); the run
/// summary still sees every step.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    #[serde(default = "one_u64")]
    pub body_every: u64,
    #[serde(default = "one_u64")]
    pub wake_every: u64,
    #[serde(default = "one_u64")]
    pub loads_every: u64,
    #[serde(default = "one_u64")]
    pub recoil_every: u64,
    #[serde(default = "one_u64")]
    pub drag_every: u64,
    #[serde(default = "one_u64")]
    pub beam_every: u64,
    /// Written only by free-swimming runs; recorded in the case only when set.
    #[serde(default = "one_u64", skip_serializing_if = "is_one")]
    pub swim_every: u64,
}

fn one_u64() -> u64 {
    1
}

fn is_one(n: &u64) -> bool {
    *n == 1
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection {
            body_every: 1,
            wake_every: 1,
            loads_every: 1,
            recoil_every: 1,
            drag_every: 1,
            beam_every: 1,
            swim_every: 1,
        }
    }
}

impl OutputSection {
    fn every(&self) -> [(TopicId, u64); 7] {
        [
            (TopicId::Body, self.body_every),
            (TopicId::Wake, self.wake_every),
            (TopicId::Loads, self.loads_every),
            (TopicId::Recoil, self.recoil_every),
            (TopicId::Drag, self.drag_every),
            (TopicId::Beam, self.beam_every),
            (TopicId::Swim, self.swim_every),
        ]
    }

    /// The writers' schedule.
    pub fn schedule(&self) -> Schedule {
        self.every()
            .into_iter()
            .fold(Schedule::default(), |s, (id, n)| s.every(id, n))
    }

    fn validate(&self) -> Result<(), CaseError> {
        for (id, n) in self.every() {
            if n == 0 {
                return Err(bad(
                    &format!("output.{}", id.spec().every),
                    n,
                    "an integer >= 1",
                ));
            }
        }
        Ok(())
    }
}

/// The `[beam]` section.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BeamSection {
    /// `large` (6.15, default), `small` (6.17) or `small-rotary` (6.49).
    #[serde(default)]
    pub model: BeamModel,
}

/// The body and its discretisation.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    /// Number of panels N.
    #[serde(rename = "N")]
    pub n: usize,
    #[serde(default = "default_panelling")]
    pub panelling: Panelling,
    /// Body length l.
    #[serde(default = "one")]
    pub l: f64,
    /// Body mass per unit span M_b (eq 3.1), uniformly distributed; 0 for a massless plate.
    /// For the lattice (`flow.model = "lattice"`) the whole body's mass over the span 2 l_Y,
    /// as its loads are the whole body's (Section 4.6.1: 1.3 at AR 20 is 0.065 per span).
    #[serde(rename = "M_b", default)]
    pub mass: f64,
    /// A tabulated mass distribution m_b(s) instead of the uniform M_b / l.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub mass_table: Option<MassTable>,
}

/// Mass per unit length m_b at arc lengths s covering [0, l], interpolated by a natural
/// cubic spline; M_b is its integral.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MassTable {
    pub s: Vec<f64>,
    pub m_b: Vec<f64>,
}

/// The prescribed motion. `U` is the swimming speed (in -X).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Motion {
    /// Steady flat plate at incidence alpha, starting vortex at infinity (Section 2.5).
    Steady {
        #[serde(rename = "U", default = "one")]
        speed: f64,
        /// Incidence in radians, nose up.
        alpha: f64,
    },
    /// Plate at incidence alpha started impulsively from rest (Section 2.9).
    Impulsive {
        #[serde(rename = "U", default = "one")]
        speed: f64,
        alpha: f64,
    },
    /// Pitching and heaving plate, h_z = Re([A - iB(s - b)] e^{i omega t}) (eqs 2.94-2.95).
    PitchHeave {
        #[serde(rename = "U", default = "one")]
        speed: f64,
        #[serde(rename = "A")]
        heave: f64,
        #[serde(rename = "B")]
        pitch: f64,
        /// Pitch axis b, arc length from the nose.
        b: f64,
        omega: f64,
    },
    /// Travelling wave h_z = Re([A e^{alpha s} - iB(s^beta - b)] e^{i(ks - omega t + xi)}) on an
    /// inextensible waving plate (eqs 3.2-3.6).
    Waving {
        #[serde(rename = "U", default = "one")]
        speed: f64,
        #[serde(rename = "A")]
        a: f64,
        #[serde(default)]
        alpha: f64,
        #[serde(rename = "B", default)]
        b_amp: f64,
        #[serde(default = "one")]
        beta: f64,
        #[serde(default)]
        b: f64,
        k: f64,
        omega: f64,
        #[serde(default)]
        xi: f64,
        /// Free swimming (thesis Chapter 7): the forward speed follows Newton's law instead
        /// of being imposed; `U` is then only the reference speed (see `free_swimming`).
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        free: bool,
        /// Free swimming's starting forward speed, on the reference U (0: from rest).
        #[serde(rename = "U0", default, skip_serializing_if = "is_zero")]
        u0: f64,
    },
    /// A travelling wave from measured kinematics: h_z = a(s) cos(phi(s) - omega t), the
    /// amplitude a and phase phi (radians) tabulated at arc lengths s covering [0, l] and
    /// interpolated by natural cubic splines; inextensible as `waving`.
    WavingTable {
        #[serde(rename = "U", default = "one")]
        speed: f64,
        omega: f64,
        s: Vec<f64>,
        amplitude: Vec<f64>,
        phase: Vec<f64>,
        /// Free swimming (thesis Chapter 7): the forward speed follows Newton's law instead
        /// of being imposed; `U` is then only the reference speed (see `free_swimming`).
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        free: bool,
        /// Free swimming's starting forward speed, on the reference U (0: from rest).
        #[serde(rename = "U0", default, skip_serializing_if = "is_zero")]
        u0: f64,
    },
    /// Plate at zero incidence in the oscillating stream U (1 + B cos omega t) (Section 5.4).
    Surge {
        #[serde(rename = "U", default = "one")]
        speed: f64,
        #[serde(rename = "B")]
        amplitude: f64,
        omega: f64,
    },
    /// Chopra's large-amplitude heave, small angle of attack (eqs 2.111-2.115).
    Chopra {
        #[serde(rename = "U", default = "one")]
        speed: f64,
        /// Trailing-edge heave amplitude.
        h: f64,
        alpha_0: f64,
        omega: f64,
    },
}

/// Time step and run length: `dt` or `steps_per_period`, and `steps`, `periods` or `t_end`.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps_per_period: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub periods: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_end: Option<f64>,
    /// A coarser first stretch (Table 4.3's dt_0 until t_1): steps of `start_dt` until
    /// `start_until`, then `dt`. The run's length counts both.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_dt: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_until: Option<f64>,
}

/// Shedding, roll-up and simplification of the wake (Sections 2.3.3, 2.7).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WakeSection {
    /// Panels: the shed vortex stands this fraction k of the step back along the sheet it
    /// lumps. Lattice: the trailing-edge rings' aft leg, the front of the row the step sheds,
    /// stands k U dt behind the trailing edge.
    #[serde(default = "default_k")]
    pub k: f64,
    /// Roll the wake up (eq 2.79); false freezes it where shed (small amplitude).
    #[serde(default = "yes")]
    pub rollup: bool,
    #[serde(default = "default_core")]
    pub core: CoreModel,
    #[serde(default = "default_core_radius")]
    pub core_radius: f64,
    /// Amalgamation distance D_A behind the trailing edge (eqs 2.80-2.82); absent: never.
    #[serde(rename = "D_A", skip_serializing_if = "Option::is_none", default)]
    pub d_a: Option<f64>,
    /// Truncation distance D_T behind the trailing edge; absent: never.
    #[serde(rename = "D_T", skip_serializing_if = "Option::is_none", default)]
    pub d_t: Option<f64>,
    /// Lattice: wake size in segments from which its velocities are summed by the 3D
    /// treecode; absent: `treecode3d::TREE_SEGMENTS`, where the measured cost crosses over.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub tree_segments: Option<usize>,
}

impl Default for WakeSection {
    fn default() -> Self {
        WakeSection {
            k: default_k(),
            rollup: true,
            core: default_core(),
            core_radius: default_core_radius(),
            d_a: None,
            d_t: None,
            tree_segments: None,
        }
    }
}

/// Leading-edge suction (eqs 2.74-2.75).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SuctionSection {
    /// Fraction a of the leading panel; default 1/pi (uniform) or 4/pi^2 (cosine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a: Option<f64>,
}

/// Lighthill's recoil correction (Section 3.3).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RecoilSection {
    #[serde(default)]
    pub enabled: bool,
    /// Switch-on time t_r in periods of the motion (t_r / T).
    #[serde(rename = "t_r_over_T", default)]
    pub t_r_periods: f64,
    /// Converged when the force and moment residuals are below this fraction of the
    /// hydrodynamic force and moment.
    #[serde(default = "default_recoil_tolerance")]
    pub tolerance: f64,
    /// The full recoil (Section 5.6): also solve the streamwise recoil R_X so that the
    /// streamwise force (skin friction included) balances the forward momentum.
    #[serde(default)]
    pub streamwise: bool,
}

impl Default for RecoilSection {
    fn default() -> Self {
        RecoilSection {
            enabled: false,
            t_r_periods: 0.0,
            tolerance: default_recoil_tolerance(),
            streamwise: false,
        }
    }
}

fn default_recoil_tolerance() -> f64 {
    1e-10
}

fn one() -> f64 {
    1.0
}
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}
fn yes() -> bool {
    true
}
fn default_k() -> f64 {
    0.25
}
fn default_core() -> CoreModel {
    CoreModel::Rankine
}
fn default_core_radius() -> f64 {
    1e-6
}
fn default_panelling() -> Panelling {
    Panelling::Cosine
}

impl Case {
    /// Loads a built-in case by name or a TOML file by path, applies `key=value` overrides
    /// and validates the result.
    pub fn load(name_or_path: &str, overrides: &[String]) -> Result<Case, CaseError> {
        let (text, origin) = match builtin(name_or_path) {
            Some(text) => (text.to_string(), format!("built-in case {name_or_path}")),
            None => {
                let path = Path::new(name_or_path);
                if !path.exists() {
                    let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
                    return Err(CaseError(format!(
                        "no built-in case or file named '{name_or_path}' (built-in cases: {})",
                        names.join(", ")
                    )));
                }
                let text = std::fs::read_to_string(path)
                    .map_err(|e| CaseError(format!("cannot read {name_or_path}: {e}")))?;
                (text, name_or_path.to_string())
            }
        };
        Case::parse(&text, overrides).map_err(|e| CaseError(format!("{origin}: {}", e.0)))
    }

    /// Parses case TOML, applies overrides, validates.
    pub fn parse(text: &str, overrides: &[String]) -> Result<Case, CaseError> {
        let mut table: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        let mut checked = table.clone();
        for kv in overrides {
            apply_override(&mut checked, kv)?;
        }
        motion_types(&checked)?;
        let case: Case = if overrides.is_empty() {
            // Parsed as written, so an error names the line of the user's own file.
            toml::from_str(text).map_err(|e| toml_error(text, &e))?
        } else {
            for kv in overrides {
                apply_override(&mut table, kv)?;
            }
            let text = toml::to_string(&table).map_err(|e| CaseError(e.to_string()))?;
            // The text is regenerated: its line numbers are not the user's, its lines are.
            toml::from_str(&text).map_err(|e| {
                let CaseError(msg) = toml_error(&text, &e);
                CaseError(match msg.split_once(" at line ") {
                    Some((what, at)) => format!(
                        "{what} (with the --set overrides) in {}",
                        at.split_once(' ')
                            .map_or(at, |(_, line)| line.trim_matches(['(', ')']))
                    ),
                    None => msg,
                })
            })?
        };
        case.validate()?;
        Ok(case)
    }

    /// The case as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a case always serialises")
    }

    /// The case with every choice made explicit: the time step and the number of steps as
    /// `time.dt` and `time.steps` (whichever of steps_per_period, periods or t_end gave
    /// them), the suction fraction `suction.a` in use. It runs exactly as `self` does.
    pub fn resolved(&self) -> Result<Case, CaseError> {
        let (dt, steps) = self.timing()?;
        let mut case = self.clone();
        case.time = TimeSection {
            dt: Some(dt),
            steps: Some(steps),
            start_dt: self.time.start_dt,
            start_until: self.time.start_until,
            ..TimeSection::default()
        };
        case.suction.a = Some(self.suction_fraction());
        Ok(case)
    }

    /// Checks every numeric field against its allowed range.
    pub fn validate(&self) -> Result<(), CaseError> {
        self.flow.validate(self.body.l)?;
        self.output.validate()?;
        let b = &self.body;
        if !(2..=20_000).contains(&b.n) {
            return Err(bad("body.N", b.n, "an integer in [2, 20000]"));
        }
        positive("body.l", b.l)?;
        non_negative("body.M_b", b.mass)?;
        if let Some(table) = &b.mass_table {
            let spline_ok = table.m_b.len() == table.s.len()
                && Spline::new(&table.s, &table.m_b).is_some()
                && table.m_b.iter().all(|&m| m >= 0.0);
            if !spline_ok {
                return Err(bad(
                    "body.mass_table",
                    format!("s = {:?}, m_b = {:?}", table.s, table.m_b),
                    "strictly increasing s with as many finite m_b >= 0",
                ));
            }
            if table.s[0] > 0.0 || table.s[table.s.len() - 1] < b.l {
                return Err(bad(
                    "body.mass_table.s",
                    format!("{:?}", table.s),
                    "covering [0, l]",
                ));
            }
            if b.mass != 0.0 {
                return Err(CaseError(
                    "body: give M_b (uniform) or mass_table, not both".into(),
                ));
            }
        }
        match &self.motion {
            &Motion::WavingTable {
                speed,
                omega,
                ref s,
                ref amplitude,
                ref phase,
                ..
            } => {
                positive("motion.U", speed)?;
                positive("motion.omega", omega)?;
                for (field, column) in [("motion.amplitude", amplitude), ("motion.phase", phase)] {
                    if let Some(v) = column.iter().find(|v| !v.is_finite()) {
                        return Err(bad(
                            field,
                            format!("{column:?}"),
                            &format!("finite values ({v} is not)"),
                        ));
                    }
                    if column.len() != s.len() {
                        return Err(bad(
                            field,
                            format!("{} values", column.len()),
                            &format!("as many values as motion.s ({})", s.len()),
                        ));
                    }
                    if Spline::new(s, column).is_none() {
                        return Err(bad(
                            "motion.s",
                            format!("{s:?}"),
                            "at least 2 finite, strictly increasing arc lengths with finite values",
                        ));
                    }
                }
                if s[0] > 0.0 || s[s.len() - 1] < b.l {
                    return Err(bad("motion.s", format!("{s:?}"), "a table covering [0, l]"));
                }
            }
            &Motion::Steady { speed, alpha } | &Motion::Impulsive { speed, alpha } => {
                positive("motion.U", speed)?;
                in_range(
                    "motion.alpha",
                    alpha,
                    -PI / 2.0,
                    PI / 2.0,
                    "in (-pi/2, pi/2)",
                )?;
            }
            &Motion::PitchHeave {
                speed,
                heave,
                pitch,
                b: axis,
                omega,
            } => {
                positive("motion.U", speed)?;
                finite("motion.A", heave)?;
                in_range("motion.B", pitch, -1.0, 1.0, "in (-1, 1) (eq 2.95)")?;
                finite("motion.b", axis)?;
                positive("motion.omega", omega)?;
            }
            &Motion::Waving {
                speed,
                a,
                alpha,
                b_amp,
                beta,
                b,
                k,
                omega,
                xi,
                ..
            } => {
                positive("motion.U", speed)?;
                for (f, v) in [
                    ("motion.A", a),
                    ("motion.alpha", alpha),
                    ("motion.B", b_amp),
                    ("motion.b", b),
                    ("motion.k", k),
                    ("motion.xi", xi),
                ] {
                    finite(f, v)?;
                }
                if !(beta.is_finite() && beta >= 1.0) {
                    return Err(bad("motion.beta", beta, "a finite number >= 1"));
                }
                positive("motion.omega", omega)?;
            }
            &Motion::Surge {
                speed,
                amplitude,
                omega,
            } => {
                positive("motion.U", speed)?;
                in_range("motion.B", amplitude, -1.0, 1.0, "in (-1, 1)")?;
                positive("motion.omega", omega)?;
            }
            &Motion::Chopra {
                speed,
                h,
                alpha_0,
                omega,
            } => {
                positive("motion.U", speed)?;
                finite("motion.h", h)?;
                in_range(
                    "motion.alpha_0",
                    alpha_0,
                    -PI / 2.0,
                    PI / 2.0,
                    "in (-pi/2, pi/2)",
                )?;
                positive("motion.omega", omega)?;
            }
        }
        let w = &self.wake;
        in_range("wake.k", w.k, 0.0, 1.0, "in (0, 1)")?;
        non_negative("wake.core_radius", w.core_radius)?;
        if let Some(d) = w.d_a {
            positive("wake.D_A", d)?;
        }
        if let Some(d) = w.d_t {
            positive("wake.D_T", d)?;
        }
        if let Some(a) = self.suction.a {
            in_range("suction.a", a, 0.0, 1.0, "in (0, 1)")?;
        }
        let r = &self.recoil;
        non_negative("recoil.t_r_over_T", r.t_r_periods)?;
        in_range("recoil.tolerance", r.tolerance, 0.0, 1.0, "in (0, 1)")?;
        if r.streamwise && !r.enabled {
            return Err(CaseError(
                "recoil.streamwise = true: the full recoil needs recoil.enabled = true".into(),
            ));
        }
        self.validate_free()?;
        if r.enabled && (self.is_steady() || self.midline().period().is_none()) {
            return Err(CaseError(
                "recoil.enabled: recoil needs a periodic motion (t_r is in periods)".into(),
            ));
        }
        if let Some(bl) = &self.boundary_layer {
            positive("boundary_layer.Re", bl.re)?;
            in_range(
                "boundary_layer.s0",
                bl.s0,
                0.0,
                1.0,
                "in (0, 1) body lengths",
            )?;
            if !(3..=100_000).contains(&bl.stations) {
                return Err(bad(
                    "boundary_layer.stations",
                    bl.stations,
                    "an integer in [3, 100000]",
                ));
            }
            if !(4..=10_000).contains(&bl.j) {
                return Err(bad("boundary_layer.J", bl.j, "an integer in [4, 10000]"));
            }
            positive("boundary_layer.zeta_max", bl.zeta_max)?;
            if !(bl.stretch.is_finite() && bl.stretch >= 1.0) {
                return Err(bad(
                    "boundary_layer.stretch",
                    bl.stretch,
                    "a finite number >= 1",
                ));
            }
            non_negative("boundary_layer.t_start_over_T", bl.t_start_periods)?;
            if self.is_steady() || self.midline().period().is_none() {
                return Err(CaseError(
                    "boundary_layer: needs a periodic motion (t_start is in periods)".into(),
                ));
            }
        }
        self.timing()?;
        self.physics().map(|_| ())
    }

    /// What the case asks that the model answers poorly (printed before a run), beyond the
    /// hard limits that [`Case::validate`] refuses: results become doubtful, or the run needs
    /// over 2 GB of memory.
    pub fn warnings(&self) -> Vec<String> {
        self.physics().unwrap_or_default()
    }

    /// The checks of what the model means, beyond each field's own range: an error beyond a
    /// hard limit, a warning (returned) where results become doubtful.
    fn physics(&self) -> Result<Vec<String>, CaseError> {
        let mut warn = Vec::new();
        self.inextensible()?;
        let (dt, steps) = self.timing()?;
        // The run summary's means are over the last period of steps of dt.
        if let (Some((_, n0)), Some(period)) = (self.start_steps(dt)?, self.midline().period())
            && (steps.saturating_sub(n0) as f64) < period / dt - 0.5
        {
            warn.push(format!(
                "time.start_until: less than a period of steps of dt = {dt} follows it, so the \
                 summary's last-period means mix the two steps"
            ));
        }
        let (l, n, u) = (self.body.l, self.body.n as f64, self.speed());
        let panels = self.flow.model == FlowKind::Panels;
        // A plate at zero incidence in a surging stream sheds no vorticity: its wake and step
        // need no resolving.
        let sheds = !self.is_steady() && !matches!(self.motion, Motion::Surge { .. });
        let omega = self.omega().filter(|_| sheds);
        // The wake's wavelength 2 pi U / omega against the panel length l / N: a sheet of
        // vortices a panel apart cannot carry a wave shorter than two panels (error) and
        // carries one shorter than eight poorly (warning).
        if let (Some(omega), true) = (omega, panels) {
            let per_wave = 2.0 * PI * u / omega / (l / n);
            if per_wave < 2.0 {
                return Err(bad(
                    "motion.omega",
                    Num(omega),
                    &format!(
                        "at most {:.4} here: the wake's wavelength 2 pi U / omega must span two panels of l / N = {:.4} (it spans {per_wave:.3e})",
                        2.0 * PI * u / (2.0 * l / n),
                        l / n
                    ),
                ));
            }
            if per_wave < 8.0 {
                warn.push(format!(
                    "motion.omega = {omega}: the wake's wavelength spans {per_wave:.1} panels; below 8 the shed vorticity is poorly resolved (raise body.N)"
                ));
            }
        }
        // Steps per period: the motion needs 8 steps a period to be sampled at all (error),
        // 20 for the time differences of the loads to mean much (warning).
        if let Some(period) = self.midline().period().filter(|_| !self.is_steady()) {
            let per = period / dt;
            let field = if self.time.steps_per_period.is_some() {
                "time.steps_per_period"
            } else {
                "time.dt"
            };
            let value = Num(self.time.steps_per_period.unwrap_or(dt));
            if per < 8.0 {
                return Err(bad(
                    field,
                    &value,
                    &format!(
                        "at least 8 steps a period of {period:.4} (dt <= {:.4e}); this gives {per:.3}",
                        period / 8.0
                    ),
                ));
            }
            if per < 20.0 {
                warn.push(format!(
                    "{field} = {value}: {per:.1} steps a period; below 20 the loads' time differences are poor"
                ));
            }
        }
        // The step against the panel length: the shed vortex goes k U dt behind the trailing
        // edge. Under a thousandth of a panel it sits on the edge and the pressure's
        // d(phi)/dt is round-off over dt (dt = 1e-300 gave C_L = 1e299); over ten panels a
        // step the wake is not resolved (errors); outside 0.02 to 2 doubtful (warning).
        if panels && sheds {
            let ratio = u * dt / (l / n);
            let field = match (self.time.dt, self.time.steps_per_period) {
                (_, Some(_)) => "time.steps_per_period",
                _ => "time.dt",
            };
            let value = Num(self.time.steps_per_period.unwrap_or(dt));
            if !(1e-3..=10.0).contains(&ratio) {
                return Err(bad(
                    field,
                    &value,
                    &format!(
                        "such that U dt / (l / N) is in [0.001, 10], dt in [{:.3e}, {:.3e}] (it is {ratio:.3e}; eq 2.93 takes 1)",
                        1e-3 * l / (n * u),
                        10.0 * l / (n * u)
                    ),
                ));
            }
            if !(0.02..=2.0).contains(&ratio) {
                warn.push(format!(
                    "{field} = {value}: the body moves {ratio:.3} panels a step; outside 0.02 to 2 the shed wake is doubtful (eq 2.93 takes 1)"
                ));
            }
        }
        if let Some(bl) = &self.boundary_layer {
            // The layer at the tail is about 5 l / sqrt(Re) thick: at Re = 100 half the body,
            // where thin-layer equations mean nothing; beyond 1e8 no layer stays laminar.
            // Below 1e3 (a layer over 0.16 l) and beyond 5e5 (transition on a flat plate)
            // the laminar layer is doubtful.
            if !(100.0..=1e8).contains(&bl.re) {
                return Err(bad(
                    "boundary_layer.Re",
                    Num(bl.re),
                    "in [100, 1e8]: the laminar thin-layer model holds between (its thickness at the tail is 5 l / sqrt(Re))",
                ));
            }
            if !(1e3..=5e5).contains(&bl.re) {
                warn.push(format!(
                    "boundary_layer.Re = {}: outside 1e3 to 5e5 a laminar boundary layer is doubtful (thick, or past transition)",
                    bl.re
                ));
            }
        }
        // M_b is mass per span on rho l^2: a fish is 0.02 to 0.1 (a tenth of its length thick
        // at the water's density). Over 1 is denser than lead at that thickness (warning);
        // over 100 no body is that heavy and the recoil is round-off (error; 1e300
        // overflowed the inertia).
        let mass = self.mass_per_span();
        if mass > 100.0 {
            let field = if self.body.mass_table.is_some() {
                "body.mass_table.m_b"
            } else {
                "body.M_b"
            };
            return Err(bad(
                field,
                Num(mass),
                "a body mass per span of at most 100 rho l^2 (a fish is about 0.05)",
            ));
        }
        if mass > 1.0 {
            warn.push(format!(
                "body mass M_b = {mass}: over 1 rho l^2 is denser than lead at a fish's thickness"
            ));
        }
        let bytes = self.memory_estimate(steps);
        if bytes > 2e9 {
            let lu = if panels && n >= 5000.0 {
                format!(
                    "; each step factors a {} x {} matrix ({:.1e} flops: minutes)",
                    self.body.n,
                    self.body.n,
                    2.0 / 3.0 * n.powi(3)
                )
            } else {
                String::new()
            };
            warn.push(format!(
                "this run needs about {:.1} GB of memory (body.N = {}, time.steps = {steps}){lu}",
                bytes / 1e9,
                self.body.n
            ));
        }
        Ok(warn)
    }

    /// Bytes a run needs, roughly: the influence matrix and its LU factors (2 x 8 N^2 with
    /// panels), the run summary and the wake (about 200 bytes a step), the boundary layer's
    /// profiles (both sides, two time levels, three arrays of J + 1).
    pub fn memory_estimate(&self, steps: u64) -> f64 {
        let n = self.body.n as f64;
        let matrix = match self.flow.model {
            FlowKind::Panels => 2.0 * 8.0 * n * n,
            FlowKind::ElongatedBody => 0.0,
            FlowKind::Lattice => {
                let rings = n * self.flow.n_span.unwrap_or(0) as f64;
                2.0 * 8.0 * rings * rings
            }
        };
        let layer = self.boundary_layer.as_ref().map_or(0.0, |b| {
            2.0 * 2.0 * 3.0 * 8.0 * b.stations as f64 * (b.j as f64 + 1.0)
        });
        matrix + 200.0 * steps as f64 + layer
    }

    /// The angular frequency of a periodic motion.
    fn omega(&self) -> Option<f64> {
        match self.motion {
            Motion::PitchHeave { omega, .. }
            | Motion::Waving { omega, .. }
            | Motion::WavingTable { omega, .. }
            | Motion::Surge { omega, .. }
            | Motion::Chopra { omega, .. } => Some(omega),
            Motion::Steady { .. } | Motion::Impulsive { .. } => None,
        }
    }

    /// The body's mass M_b (per unit span in 2D, the whole body's for the lattice), or the
    /// integral of the mass table (trapezoidal).
    pub fn body_mass(&self) -> f64 {
        match &self.body.mass_table {
            Some(t) => {
                t.s.windows(2)
                    .zip(t.m_b.windows(2))
                    .map(|(s, m)| 0.5 * (s[1] - s[0]) * (m[0] + m[1]))
                    .sum()
            }
            None => self.body.mass,
        }
    }

    /// The travelling wave's slope |dh_z/ds| stays below 1 (eq 3.4: dx/ds = sqrt(1 - h_s^2)
    /// is real), or a case error naming the amplitude and its limit.
    fn inextensible(&self) -> Result<(), CaseError> {
        let wave = match self.midline_wave() {
            Some(w) => w,
            None => return Ok(()),
        };
        let (slope, at) = wave.max_slope();
        if slope < 1.0 {
            return Ok(());
        }
        let why = format!(
            "the wave's slope |dh_z/ds| reaches {slope:.4} at s = {at:.3}, and inextensibility (eq 3.4) needs it below 1"
        );
        match &wave.envelope {
            Envelope::Analytic { a, b_amp, .. } => {
                // The largest A that keeps the slope below 1, the rest as given.
                let with_a = |a_new: f64| {
                    let mut w = wave.clone();
                    if let Envelope::Analytic { a, .. } = &mut w.envelope {
                        *a = a_new;
                    }
                    w.max_slope().0
                };
                if with_a(0.0) >= 1.0 {
                    return Err(bad("motion.B", b_amp, &format!("smaller: {why}")));
                }
                let (mut lo, mut hi) = (0.0, *a);
                for _ in 0..50 {
                    let mid = 0.5 * (lo + hi);
                    if with_a(mid) < 1.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                Err(bad(
                    "motion.A",
                    a,
                    &format!("below {lo:.4} with the other motion parameters: {why}"),
                ))
            }
            Envelope::Table { .. } => Err(bad(
                "motion.amplitude",
                "the table",
                &format!("at most {:.4} times these values: {why}", 1.0 / slope),
            )),
        }
    }

    /// The travelling wave of a waving motion.
    fn midline_wave(&self) -> Option<TravellingWave> {
        let l = self.body.l;
        match self.motion {
            Motion::Waving {
                a,
                alpha,
                b_amp,
                beta,
                b,
                k,
                omega,
                xi,
                ..
            } => Some(TravellingWave {
                length: l,
                omega,
                envelope: Envelope::Analytic {
                    a,
                    alpha,
                    b_amp,
                    beta,
                    b,
                    k,
                    xi,
                },
            }),
            Motion::WavingTable {
                omega,
                ref s,
                ref amplitude,
                ref phase,
                ..
            } => Some(TravellingWave {
                length: l,
                omega,
                envelope: Envelope::Table {
                    amplitude: Spline::new(s, amplitude)?,
                    phase: Spline::new(s, phase)?,
                },
            }),
            _ => None,
        }
    }

    /// Start time of the boundary layer, if there is one.
    pub fn boundary_layer_start(&self) -> Option<f64> {
        let bl = self.boundary_layer.as_ref()?;
        Some(bl.t_start_periods * self.midline().period()?)
    }

    /// Time step and number of steps, resolved from the [time] section.
    pub fn timing(&self) -> Result<(f64, u64), CaseError> {
        let t = &self.time;
        let period = self.midline().period();
        let dt = match (t.dt, t.steps_per_period) {
            (Some(_), Some(_)) => {
                return Err(CaseError(
                    "time: give dt or steps_per_period, not both".into(),
                ));
            }
            (Some(dt), None) => positive("time.dt", dt)?,
            (None, Some(n)) => {
                let n = positive("time.steps_per_period", n)?;
                let Some(period) = period else {
                    return Err(CaseError(
                        "time.steps_per_period: this motion is not periodic; give time.dt".into(),
                    ));
                };
                period / n
            }
            // Eq 2.93: a panel length per step.
            (None, None) => self.body.l / (self.body.n as f64 * self.speed()),
        };
        let start = self.start_steps(dt)?;
        // The steps to t_end: the first stretch's, then steps of dt (a run that ends within
        // the first stretch has only its steps).
        let steps_to = |t_end: f64| -> Result<u64, CaseError> {
            match start {
                Some((dt0, n0)) if t_end <= n0 as f64 * dt0 => steps_for(self, t_end, dt0),
                Some((dt0, n0)) => Ok(n0 + steps_for(self, t_end - n0 as f64 * dt0, dt)?),
                None => steps_for(self, t_end, dt),
            }
        };
        let steps = match (t.steps, t.periods, t.t_end) {
            (Some(n), None, None) => n,
            (None, Some(p), None) => {
                let p = positive("time.periods", p)?;
                let Some(period) = period else {
                    return Err(CaseError(
                        "time.periods: this motion is not periodic; give time.t_end or time.steps"
                            .into(),
                    ));
                };
                steps_to(p * period)?
            }
            (None, None, Some(t_end)) => {
                let t_end = positive("time.t_end", t_end)?;
                if t_end < 0.5 * dt {
                    return Err(bad(
                        "time.t_end",
                        t_end,
                        &format!("at least one time step, dt = {dt}"),
                    ));
                }
                steps_to(t_end)?
            }
            (None, None, None) => {
                return Err(CaseError(
                    "time: give one of steps, periods or t_end".into(),
                ));
            }
            _ => {
                return Err(CaseError(
                    "time: give only one of steps, periods or t_end".into(),
                ));
            }
        };
        if !(1..=50_000_000).contains(&steps) {
            return Err(bad("time.steps", steps, "in [1, 50000000]"));
        }
        Ok((dt, steps))
    }

    /// The first stretch's step and number of steps (`time.start_dt` until
    /// `time.start_until`), when the case has one; `dt` is the run's step after it.
    fn start_steps(&self, dt: f64) -> Result<Option<(f64, u64)>, CaseError> {
        let t = &self.time;
        let (dt0, until) = match (t.start_dt, t.start_until) {
            (None, None) => return Ok(None),
            (Some(dt0), Some(until)) => (
                positive("time.start_dt", dt0)?,
                positive("time.start_until", until)?,
            ),
            _ => {
                return Err(CaseError(
                    "time: give start_dt and start_until together (a first stretch of steps \
                     start_dt until t = start_until)"
                        .into(),
                ));
            }
        };
        if self.free_start().is_some() {
            return Err(CaseError(
                "time.start_dt: a free run (motion.free) keeps one time step".into(),
            ));
        }
        let n0 = (until / dt0).round();
        if !(1.0..=5e7).contains(&n0) {
            return Err(bad(
                "time.start_until",
                Num(until),
                &format!("at least one step of start_dt = {dt0} and at most 5e7"),
            ));
        }
        if dt0 == dt {
            return Ok(None);
        }
        Ok(Some((dt0, n0 as u64)))
    }

    /// The run's time grid: steps of `time.dt` (or as [`Case::timing`] gives it), after the
    /// first stretch of `time.start_dt` when there is one.
    pub fn clock(&self) -> Result<Clock, CaseError> {
        let (dt, _) = self.timing()?;
        Ok(Clock {
            dt,
            start: self.start_steps(dt)?,
        })
    }

    /// Swimming speed U.
    pub fn speed(&self) -> f64 {
        match self.motion {
            Motion::Steady { speed, .. }
            | Motion::Impulsive { speed, .. }
            | Motion::PitchHeave { speed, .. }
            | Motion::Waving { speed, .. }
            | Motion::WavingTable { speed, .. }
            | Motion::Surge { speed, .. }
            | Motion::Chopra { speed, .. } => speed,
        }
    }

    /// Free swimming's starting speed U0 on the reference U, if `motion.free` is set.
    pub fn free_start(&self) -> Option<f64> {
        match self.motion {
            Motion::Waving { free: true, u0, .. } | Motion::WavingTable { free: true, u0, .. } => {
                Some(u0)
            }
            _ => None,
        }
    }

    /// Free swimming's demands: a starting speed >= 0, the full recoil from the first step
    /// (it is the streamwise equation of motion) and a body with mass.
    fn validate_free(&self) -> Result<(), CaseError> {
        let (free, u0) = match self.motion {
            Motion::Waving { free, u0, .. } | Motion::WavingTable { free, u0, .. } => (free, u0),
            _ => return Ok(()),
        };
        if !free {
            if u0 != 0.0 {
                return Err(bad("motion.U0", u0, "used only with motion.free = true"));
            }
            return Ok(());
        }
        if !(u0.is_finite() && u0 >= 0.0) {
            return Err(bad(
                "motion.U0",
                u0,
                "a finite number >= 0 (on the reference U)",
            ));
        }
        let r = &self.recoil;
        if !(r.enabled && r.streamwise && r.t_r_periods == 0.0) {
            return Err(CaseError(
                "motion.free = true: needs the full recoil from the first step \
                 (recoil.enabled = true, recoil.streamwise = true, recoil.t_r_over_T = 0)"
                    .into(),
            ));
        }
        if self.body_mass() <= 0.0 {
            return Err(bad(
                "body.M_b",
                self.body_mass(),
                "> 0 with motion.free = true (the body's mass sets its acceleration)",
            ));
        }
        Ok(())
    }

    /// Whether the flow is solved as steady (no shedding, Section 2.5).
    pub fn is_steady(&self) -> bool {
        matches!(self.motion, Motion::Steady { .. })
    }

    /// The body-frame midline this case prescribes.
    pub fn midline(&self) -> Box<dyn Midline> {
        let l = self.body.l;
        match self.motion {
            Motion::Steady { alpha, .. } | Motion::Impulsive { alpha, .. } => {
                Box::new(Translation { length: l, alpha })
            }
            Motion::PitchHeave {
                heave,
                pitch,
                b,
                omega,
                ..
            } => Box::new(PitchHeave {
                length: l,
                heave,
                pitch,
                axis: b,
                omega,
            }),
            Motion::Waving { .. } | Motion::WavingTable { .. } => {
                Box::new(self.midline_wave().expect("validated"))
            }
            Motion::Surge {
                speed,
                amplitude,
                omega,
            } => Box::new(Surge {
                length: l,
                speed,
                amplitude,
                omega,
            }),
            Motion::Chopra {
                speed,
                h,
                alpha_0,
                omega,
            } => Box::new(Chopra {
                length: l,
                speed,
                heave: h,
                alpha_0,
                omega,
            }),
        }
    }

    /// The span the body's loads and mass are over: the lattice's whole span 2 l_Y = AR l
    /// (a tapered planform's mean, its area over l), or 1 for a 2D model's loads per unit
    /// span.
    pub fn span(&self) -> f64 {
        let l = self.body.l;
        match (self.flow.model, self.flow.aspect_ratio, self.flow.outline()) {
            (FlowKind::Lattice, Some(ar), _) => ar * l,
            (FlowKind::Lattice, None, Some(o)) => 2.0 * o.integral(0.0, l) / l,
            _ => 1.0,
        }
    }

    /// The span at arc length s: a tapered lattice's local 2 l_Y(s), else [`Case::span`].
    pub fn span_at(&self, s: f64) -> f64 {
        match (self.flow.model, self.flow.outline()) {
            (FlowKind::Lattice, Some(o)) => 2.0 * o.at(s),
            _ => self.span(),
        }
    }

    /// The body's mass per unit span: [`Case::body_mass`] over [`Case::span`] (a 3D body's
    /// M_b is its whole mass).
    pub fn mass_per_span(&self) -> f64 {
        self.body_mass() / self.span()
    }

    /// Mass per unit length m_b(s) (eq 3.1): the table's, or uniform M_b / l; on a tapered
    /// lattice without a table M_b spread evenly over the planform's area (a plate of
    /// constant thickness), m_b = M_b 2 l_Y(s) / area.
    pub fn mass_per_length(&self, s: f64) -> f64 {
        match &self.body.mass_table {
            Some(t) => Spline::new(&t.s, &t.m_b).expect("validated").eval(s).0,
            None if self.flow.model == FlowKind::Lattice && self.flow.outline().is_some() => {
                self.body.mass * self.span_at(s) / (self.span() * self.body.l)
            }
            None => self.body.mass / self.body.l,
        }
    }

    /// Recoil switch-on time t_r, if recoil is on.
    pub fn recoil_start(&self) -> Option<f64> {
        let period = self.midline().period()?;
        self.recoil
            .enabled
            .then_some(self.recoil.t_r_periods * period)
    }

    pub fn kernel(&self) -> Kernel {
        Kernel {
            model: self.wake.core,
            radius: self.wake.core_radius,
        }
    }

    /// Suction fraction a (Section 2.6, Fig. 2.4). The defaults are the large-N limits of
    /// the a that makes eq 2.77 exact on the steady plate: 1/pi = 0.3183 for uniform and
    /// 4/pi^2 = 0.4053 for cosine panels (the thesis read 0.315 and 0.40 off Fig. 2.4).
    pub fn suction_fraction(&self) -> f64 {
        self.suction.a.unwrap_or(match self.body.panelling {
            Panelling::Uniform => 1.0 / PI,
            Panelling::Cosine => 4.0 / (PI * PI),
        })
    }
}

/// The steps to simulated time `t` at `dt`; too many is the time step's fault, named.
fn steps_for(case: &Case, t: f64, dt: f64) -> Result<u64, CaseError> {
    const MAX: f64 = 5e7;
    let steps = (t / dt).round();
    if steps <= MAX {
        return Ok(steps as u64);
    }
    let (field, value) = match case.time.steps_per_period {
        Some(n) => ("time.steps_per_period", n),
        None => ("time.dt", dt),
    };
    Err(bad(
        field,
        Num(value),
        &format!(
            "such that the run takes at most 5e7 steps (it takes {:.3e}; dt >= {:.3e})",
            steps,
            t / MAX
        ),
    ))
}

/// A number as a user reads it: 1e300, not three hundred digits.
struct Num(f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let v = self.0;
        if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

fn finite(field: &str, v: f64) -> Result<f64, CaseError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad(field, Num(v), "a finite number"))
    }
}

fn positive(field: &str, v: f64) -> Result<f64, CaseError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(bad(field, Num(v), "a finite number > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<f64, CaseError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(bad(field, Num(v), "a finite number >= 0"))
    }
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<f64, CaseError> {
    if v.is_finite() && v > lo && v < hi {
        Ok(v)
    } else {
        Err(bad(field, Num(v), allowed))
    }
}

/// One line for a TOML or schema error: the line it points at and what is wrong.
fn toml_error(text: &str, e: &toml::de::Error) -> CaseError {
    let at = e.span().map(|span| {
        let line_no = text[..span.start].matches('\n').count() + 1;
        let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
        format!(" at line {line_no} (`{line}`)")
    });
    CaseError(format!(
        "{}{}",
        e.message().trim().replace('\n', " "),
        at.unwrap_or_default()
    ))
}

/// Names a motion field of the wrong type. The motion is an internally tagged enum, and
/// serde's error for it names no field ("invalid type: sequence, expected f64" for
/// `U = [1.0]`).
fn motion_types(table: &toml::Table) -> Result<(), CaseError> {
    const NUMBERS: [&str; 11] = [
        "U", "alpha", "A", "B", "b", "omega", "beta", "k", "xi", "h", "alpha_0",
    ];
    const ARRAYS: [&str; 3] = ["s", "amplitude", "phase"];
    let Some(toml::Value::Table(motion)) = table.get("motion") else {
        return Ok(());
    };
    let number = |v: &toml::Value| matches!(v, toml::Value::Float(_) | toml::Value::Integer(_));
    for (key, value) in motion {
        let (ok, allowed) = if NUMBERS.contains(&key.as_str()) {
            (number(value), "a number")
        } else if ARRAYS.contains(&key.as_str()) {
            let ok = value.as_array().is_some_and(|a| a.iter().all(number));
            (ok, "an array of numbers")
        } else {
            continue;
        };
        if !ok {
            return Err(bad(&format!("motion.{key}"), value, allowed));
        }
    }
    Ok(())
}

/// Sets `section.key=value` in the case table; the value is read as TOML (a number, boolean,
/// string or array), or as a plain string when it is not valid TOML.
fn apply_override(table: &mut toml::Table, kv: &str) -> Result<(), CaseError> {
    let Some((key, value)) = kv.split_once('=') else {
        return Err(CaseError(format!("--set {kv}: expected key=value")));
    };
    let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut parts: Vec<&str> = key.trim().split('.').collect();
    let last = parts.pop().unwrap_or_default();
    let mut node = table;
    for p in parts {
        node = node
            .entry(p)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| CaseError(format!("--set {kv}: {p} is not a section")))?;
    }
    // A run's length and its time step each have alternative keys: setting one replaces
    // whichever of its alternatives the case gave.
    let alternatives: &[&[&str]] = &[&["steps", "periods", "t_end"], &["dt", "steps_per_period"]];
    if key.trim().starts_with("time.")
        && let Some(group) = alternatives.iter().find(|g| g.contains(&last))
    {
        for other in group.iter().filter(|k| **k != last) {
            node.remove(*other);
        }
    }
    node.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--set time.steps=50` on a case that gives t_end replaces it (it used to fail on "give
    /// only one of steps, periods or t_end"); likewise dt and steps_per_period.
    #[test]
    fn a_time_override_replaces_its_alternatives() {
        let case = Case::load("wagner", &["time.steps=50".into()]).unwrap();
        assert_eq!(case.timing().unwrap().1, 50);
        assert_eq!(case.time.t_end, None);
        let case = Case::load("saithe-2d", &["time.dt=0.01".into()]).unwrap();
        assert_eq!(case.timing().unwrap().0, 0.01);
        let case = Case::load("saithe-2d", &["time.t_end=1.6".into()]).unwrap();
        assert_eq!(case.timing().unwrap().1, 800);
    }

    /// Table 4.3's run B: 40 steps of 0.1 until 5T, then 0.025 to 8T; the run's length counts
    /// both stretches, and a bad first stretch is refused naming its field.
    #[test]
    fn a_first_stretch_of_steps_counts_in_the_run() {
        let case = Case::load("swimmer3d-large", &[]).unwrap();
        let clock = case.clock().unwrap();
        assert_eq!(clock.start, Some((0.1, 40)));
        assert_eq!(case.timing().unwrap(), (0.025, 40 + 96));
        let resolved = case.resolved().unwrap();
        assert_eq!(resolved.clock().unwrap(), clock);
        assert_eq!(resolved.timing().unwrap(), case.timing().unwrap());
        // A run that ends within the first stretch has only its steps, and is warned about.
        let short = Case::load("swimmer3d-large", &["time.start_until=7".into()]).unwrap();
        assert_eq!(short.timing().unwrap().1, 64);
        assert!(
            short
                .warnings()
                .iter()
                .any(|w| w.contains("time.start_until"))
        );
        for (set, field) in [
            ("time.start_dt=-0.1", "time.start_dt"),
            ("time.start_until=0.01", "time.start_until"),
        ] {
            let err = Case::load("swimmer3d-large", &[set.into()])
                .and_then(|c| c.validate())
                .unwrap_err();
            assert!(err.0.contains(field), "{set}: {err}");
        }
        let err = Case::load("wagner", &["time.start_dt=0.1".into()])
            .and_then(|c| c.validate())
            .unwrap_err();
        assert!(err.0.contains("start_until"), "{err}");
        let err = Case::load(
            "eel-free",
            &["time.start_dt=0.1".into(), "time.start_until=1".into()],
        )
        .and_then(|c| c.validate())
        .unwrap_err();
        assert!(err.0.contains("motion.free"), "{err}");
    }

    /// An error in a case file names the line of the file as written (it counted the lines of
    /// a regenerated TOML, without the user's comments and blank lines).
    #[test]
    fn a_case_error_names_the_users_line() {
        let text = builtin("wagner")
            .unwrap()
            .replace("N = 50", "N = \"fifty\"");
        let line = text.lines().position(|l| l.contains("fifty")).unwrap() + 1;
        let e = Case::parse(&text, &[]).unwrap_err();
        assert!(
            e.0.contains(&format!("at line {line} ")),
            "line {line}: {}",
            e.0
        );
        let e = Case::load("wagner", &["body.N=\"fifty\"".into()]).unwrap_err();
        assert!(
            e.0.contains("--set") && e.0.contains("fifty") && !e.0.contains("line"),
            "{}",
            e.0
        );
    }

    /// A t_end shorter than one step names t_end and the step (it was reported as
    /// `time.steps = 0`).
    #[test]
    fn a_t_end_shorter_than_a_step_names_t_end() {
        let e = Case::load("wagner", &["time.t_end=0.001".into()]).unwrap_err();
        assert!(
            e.0.contains("time.t_end") && e.0.contains("dt = 0.02"),
            "{}",
            e.0
        );
    }

    /// Physically impossible inputs are case errors naming the field and its limit (each
    /// passed validation before: "diverges at step 1", C_L = 1e299, C_T = 3e20, C_D = 6.6e42,
    /// a non-finite inertia; `U = [1.0]` named no field; a NaN amplitude blamed motion.s).
    #[test]
    fn impossible_physics_names_the_field() {
        let table = "name = \"t\"\n[body]\nN = 40\n[motion]\nkind = \"waving-table\"\nomega = 6.0\n\
                     s = [0.0, 0.5, 1.0]\namplitude = [0.02, nan, 0.1]\nphase = [0.0, 1.0, 2.0]\n\
                     [time]\nperiods = 1\n";
        let cases: &[(&str, &str, &[&str])] = &[
            (
                "saithe-2d",
                "motion.A=0.15",
                &["motion.A = 0.15", "below 0.1236", "eq 3.4"],
            ),
            ("wagner", "time.dt=1e-300", &["time.dt = 1e-300"]),
            (
                "wagner",
                "time.dt=1e-6",
                &["time.dt = 1e-6", "U dt / (l / N)"],
            ),
            (
                "saithe-2d",
                "time.steps_per_period=4",
                &["time.steps_per_period = 4", "8 steps a period"],
            ),
            (
                "pitch-heave",
                "motion.omega=1e12",
                &["motion.omega = 1e12", "two panels"],
            ),
            (
                "eel",
                "boundary_layer.Re=1e-300",
                &["boundary_layer.Re = 1e-300", "[100, 1e8]"],
            ),
            (
                "anguilliform-recoil",
                "body.M_b=1e300",
                &["body.M_b = 1e300", "at most 100"],
            ),
            (
                "wagner",
                "motion.U=[1.0]",
                &["motion.U = [1.0]", "a number"],
            ),
        ];
        for (case, set, expect) in cases {
            let e = Case::load(case, &[set.to_string()]).unwrap_err().0;
            for x in *expect {
                assert!(e.contains(x), "{case} {set}: {e}");
            }
            assert_eq!(e.lines().count(), 1);
        }
        let e = Case::parse(table, &[]).unwrap_err().0;
        assert!(
            e.starts_with("motion.amplitude") && e.contains("NaN"),
            "{e}"
        );
    }

    /// Doubtful inputs warn, the built-in cases do not; a run over 2 GB says so first.
    #[test]
    fn doubtful_inputs_warn() {
        for (name, _) in BUILTIN {
            let w = Case::load(name, &[]).unwrap().warnings();
            assert!(w.is_empty(), "{name}: {w:?}");
        }
        let w = Case::load("eel", &["boundary_layer.Re=1e6".into()])
            .unwrap()
            .warnings();
        assert!(w[0].contains("boundary_layer.Re = 1000000"), "{w:?}");
        let w = Case::load("wagner", &["body.N=20000".into()])
            .unwrap()
            .warnings();
        assert!(w.iter().any(|w| w.contains("6.4 GB")), "{w:?}");
        let w = Case::load("anguilliform-recoil", &["body.M_b=5".into()])
            .unwrap()
            .warnings();
        assert!(w[0].contains("denser than lead"), "{w:?}");
    }

    #[test]
    fn every_builtin_case_loads() {
        for (name, _) in BUILTIN {
            let case = Case::load(name, &[]).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(&case.name, name);
            // The recorded TOML round-trips to the same case.
            assert_eq!(Case::parse(&case.to_toml(), &[]).unwrap(), case);
        }
    }

    #[test]
    fn overrides_and_errors_name_the_field() {
        let c = Case::load(
            "wagner",
            &["body.N=20".into(), "wake.core=\"scully\"".into()],
        )
        .unwrap();
        assert_eq!(c.body.n, 20);
        assert_eq!(c.wake.core, CoreModel::Scully);
        let e = Case::load("wagner", &["body.N=0".into()]).unwrap_err();
        assert!(e.0.contains("body.N = 0"), "{e}");
        let e = Case::load("wagner", &["time.dt=-1".into()]).unwrap_err();
        assert!(e.0.contains("time.dt = -1"), "{e}");
        let e = Case::load("wagner", &["motion.alpha=nan".into()]).unwrap_err();
        assert!(e.0.contains("motion.alpha = NaN"), "{e}");
        let e = Case::load("wagner", &["body.colour=1".into()]).unwrap_err();
        assert!(e.0.contains("unknown field `colour`"), "{e}");
        let e = Case::load("no-such-case.toml", &[]).unwrap_err();
        assert!(e.0.contains("no built-in case or file"), "{e}");
    }
}
