//! undulate: unsteady vortex panel methods for large-amplitude undulatory swimming.
//!
//! The pipeline (see DESIGN.md): a [`case::Case`] describes the run; [`kinematics`] answers
//! where each material point of the body is; [`flow`] holds the 2D lumped-vortex panel method
//! and its wake; [`boundary_layer`] the viscous drag along it; [`beam`] the internal
//! mechanics; [`sim`] marches in time and hands one [`sim::StepRecord`] per step to the
//! sinks in [`record`]; [`validate`] holds the analytic references the tests compare with.

pub mod beam;
pub mod boundary_layer;
pub mod case;
pub mod flow;
pub mod kinematics;
pub mod recoil;
pub mod record;
pub mod sim;
pub mod spline;
pub mod validate;

/// A point or vector in the X-Z plane (X streamwise, Z lateral).
pub type Vec2 = nalgebra::Vector2<f64>;
