//! Replay: turns a recording back into step records and hands them to sinks, streaming.

use super::reader::Recording;
use super::{Due, Sink, StepRecord, TopicId};
use anyhow::Context;

/// Feeds every step of `rec` to the sinks, in order, one step in memory at a time; returns the
/// number of steps. Sinks are finished whatever happens.
pub fn replay(rec: &Recording, sinks: &mut [Box<dyn Sink>]) -> anyhow::Result<u64> {
    let mut current: Option<(u64, StepRecord, Due)> = None;
    let mut steps = 0;
    let result = rec.for_each_data(|topic, step, _, data| {
        if current.as_ref().is_some_and(|(s, ..)| *s != step) {
            if let Some((_, record, due)) = current.take() {
                emit(&record, &due, sinks)?;
            }
            steps += 1;
        }
        let (_, record, due) =
            current.get_or_insert_with(|| (step, StepRecord::default(), Due::NONE));
        if let Some(id) = TopicId::named(topic) {
            record
                .set_json(id, data)
                .with_context(|| format!("step {step}: {topic}"))?;
            due.set(id, true);
        }
        Ok(())
    });
    let result = result.and_then(|()| match current.take() {
        Some((_, record, due)) => {
            emit(&record, &due, sinks)?;
            Ok(steps + 1)
        }
        None => Ok(steps),
    });
    for s in sinks.iter_mut() {
        s.finish()?;
    }
    result
}

/// Hands one step to the sinks, with the topics the recording has at that step.
fn emit(record: &StepRecord, due: &Due, sinks: &mut [Box<dyn Sink>]) -> anyhow::Result<()> {
    for s in sinks.iter_mut() {
        s.record(record, due)?;
    }
    Ok(())
}
