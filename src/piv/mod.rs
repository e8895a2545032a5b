//! PIV measurements and their comparison with the simulated field (spec piv.md): the
//! canonical measured field, its derivatives, vortex identification, phase averaging, the
//! comparison metrics and the figures.

pub mod cli;
pub mod compare;
pub mod derivatives;
pub mod error;
pub mod field;
pub mod grid;
pub mod inspect;
pub mod map;
pub mod median;
pub mod metrics;
pub mod phase;
pub mod plot;
pub mod read;
pub mod report;
#[cfg(feature = "rerun")]
pub mod rerun_out;
pub mod si;
pub mod vortices;
pub mod write;

pub use error::PivError;
pub use field::{LengthUnit, PivField, SourceInfo, VelocityUnit};
pub use read::{Format, ReadOptions, read};
