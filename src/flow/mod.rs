//! Potential-flow elements and the 2D lumped-vortex panel method (Chapter 2).

pub mod kernel;
pub mod loads;
pub mod panel2d;
pub mod wake;
