//! Replay: turns a recording back into step records and hands them to sinks, streaming.

use super::reader::{Item, Recording};
use super::schemas;
use super::{Sink, StepRecord};
use anyhow::Context;

/// Feeds every step of `rec` to the sinks, in order, one step in memory at a time; returns the
/// number of steps. Sinks are finished whatever happens.
pub fn replay(rec: &Recording, sinks: &mut [Box<dyn Sink>]) -> anyhow::Result<u64> {
    let mut current: Option<(u64, Parts)> = None;
    let mut steps = 0;
    let result = rec.for_each(|item| {
        let Item::Message { topic, data, .. } = item else {
            return Ok(());
        };
        let step: u64 = serde_json::from_slice::<StepOnly>(data)?.step;
        if current.as_ref().is_some_and(|(s, _)| *s != step) {
            let (s, parts) = current.take().expect("checked");
            emit(s, parts, sinks)?;
            steps += 1;
        }
        let parts = &mut current.get_or_insert_with(|| (step, Parts::default())).1;
        match topic {
            t if t == schemas::BODY.topic => parts.body = Some(serde_json::from_slice(data)?),
            t if t == schemas::WAKE.topic => parts.wake = Some(serde_json::from_slice(data)?),
            t if t == schemas::LOADS.topic => parts.loads = Some(serde_json::from_slice(data)?),
            t if t == schemas::RECOIL.topic => parts.recoil = Some(serde_json::from_slice(data)?),
            t if t == schemas::DRAG.topic => parts.drag = Some(serde_json::from_slice(data)?),
            t if t == schemas::BEAM.topic => parts.beam = Some(serde_json::from_slice(data)?),
            _ => {}
        }
        Ok(())
    });
    let result = result.and_then(|()| match current.take() {
        Some((s, parts)) => {
            emit(s, parts, sinks)?;
            Ok(steps + 1)
        }
        None => Ok(steps),
    });
    for s in sinks.iter_mut() {
        s.finish()?;
    }
    result
}

#[derive(serde::Deserialize)]
struct StepOnly {
    step: u64,
}

#[derive(Default)]
struct Parts {
    body: Option<super::Body>,
    wake: Option<super::Wake>,
    loads: Option<super::Loads>,
    recoil: Option<super::Recoil>,
    drag: Option<super::Drag>,
    beam: Option<super::Beam>,
}

fn emit(step: u64, p: Parts, sinks: &mut [Box<dyn Sink>]) -> anyhow::Result<()> {
    let missing = |t: &str| format!("step {step} has no {t} message");
    let record = StepRecord {
        body: p.body.with_context(|| missing(schemas::BODY.topic))?,
        wake: p.wake.with_context(|| missing(schemas::WAKE.topic))?,
        loads: p.loads.with_context(|| missing(schemas::LOADS.topic))?,
        recoil: p.recoil.with_context(|| missing(schemas::RECOIL.topic))?,
        drag: p.drag,
        beam: p.beam,
    };
    for s in sinks.iter_mut() {
        s.record(&record)?;
    }
    Ok(())
}
