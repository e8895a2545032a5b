//! undulate: unsteady vortex panel methods for large-amplitude undulatory swimming.
//!
//! The pipeline (see DESIGN.md): a [`case::Case`] describes the run; [`kinematics`] answers
//! where each material point of the body is; [`body`] holds the body's segments, mass and
//! the one list of loads along it; [`flow`] the hydrodynamic models behind one interface (the
//! 2D lumped-vortex panel method and its wake, Lighthill's elongated-body theory);
//! [`recoil`] the recoil problem and its solver; [`boundary_layer`] the viscous drag along
//! the body; [`beam`] the internal mechanics; [`sim`] the runner, which marches in time and
//! hands one [`record::StepRecord`] per step to the sinks in [`record`] on their schedules;
//! [`validate`] holds the analytic references the tests compare with.

pub mod beam;
pub mod body;
pub mod boundary_layer;
pub mod case;
pub mod clock;
pub mod field;
pub mod flow;
pub mod free_swimming;
pub mod kinematics;
pub mod piv;
pub mod plot;
pub mod recoil;
pub mod record;
pub mod serde_points;
pub mod sim;
pub mod spline;
pub mod summary;
pub mod sweep;
pub mod table;
pub mod validate;

/// A point or vector in the X-Z plane (X streamwise, Z lateral).
pub type Vec2 = nalgebra::Vector2<f64>;

/// A point or vector in 3D (Y spanwise).
pub type Vec3 = nalgebra::Vector3<f64>;
