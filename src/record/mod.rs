//! Step records and their sinks: the typed messages of the recording contract (DESIGN.md),
//! the MCAP writer, the Rerun sink, reading recordings back and replaying them.

pub mod canonical;
pub mod detached;
pub mod export;
pub mod foxglove_live;
pub mod mcap_sink;
pub mod messages;
pub mod protobuf;
pub mod reader;
pub mod recover;
pub mod replay;
#[cfg(feature = "rerun")]
pub mod rerun_sink;
pub mod scene;
pub mod topics;

pub use messages::{Beam, Body, Drag, Loads, Recoil, StepRecord, Swim, Wake};
pub use topics::{Due, Schedule, TopicId};

/// Where step records go. The solver calls `record` once per step with the topics due this
/// step (the output schedule), and `finish` once at the end (also after an error), and knows
/// nothing else of what a sink does.
pub trait Sink {
    fn record(&mut self, step: &StepRecord, due: &Due) -> anyhow::Result<()>;
    fn finish(&mut self) -> anyhow::Result<()>;
}
