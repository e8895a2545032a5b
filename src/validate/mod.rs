//! Analytic references the panel method must reproduce, and the anchor table printed by
//! `undulate validate` (the integration tests assert the same anchors).

pub mod anchors;
pub mod elongated_body;
pub mod large_aspect;
pub mod lighthill;
pub mod theory;
pub mod viscous;
pub mod wu;

pub use anchors::{Anchor, Report, all_anchors, anchors_of, group_names};
