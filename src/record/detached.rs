//! A sink on a thread of its own behind a bounded queue, so that a viewer can never hold the
//! run: a slow one costs dropped viewer messages, a silent one a wait at the end up to a time
//! limit; neither slows the solver nor touches the MCAP. A viewer's troubles cost one warning,
//! at the first of them; what followed (steps dropped, how its stream ended) is said in notes.

use super::{Due, Sink, StepRecord};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::time::{Duration, Instant};

/// Steps a detached sink may fall behind before steps are dropped for it.
const QUEUE: usize = 64;

enum Message {
    Step(Box<StepRecord>, Due),
    Finish,
}

/// What a detached sink does when its queue is full.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WhenFull {
    /// Wait (a file: every step must reach it, and its failure fails the run).
    Wait,
    /// Drop the step for this sink (a live viewer: its failure is a warning).
    Drop,
}

/// Says a sink's troubles on stderr: the first as a warning, later ones as notes, from the
/// run's thread and the sink's alike.
#[derive(Clone)]
struct Reporter {
    name: Arc<str>,
    warned: Arc<AtomicBool>,
}

impl Reporter {
    fn say(&self, what: &str) {
        let kind = if self.warned.swap(true, Ordering::SeqCst) {
            "note"
        } else {
            "warning"
        };
        eprintln!("{kind}: {} {what}", self.name);
    }
}

pub struct Detached {
    reporter: Reporter,
    queue: Option<SyncSender<Message>>,
    finished: Receiver<anyhow::Result<()>>,
    when_full: WhenFull,
    limit: Duration,
    dropped: u64,
    steps: u64,
}

impl Detached {
    /// Runs `sink` on its own thread; `finish` waits at most `limit` for it to close.
    pub fn new(
        name: &str,
        mut sink: Box<dyn Sink + Send>,
        when_full: WhenFull,
        limit: Duration,
    ) -> anyhow::Result<Self> {
        let reporter = Reporter {
            name: name.into(),
            warned: Arc::default(),
        };
        let (queue, steps) = sync_channel::<Message>(QUEUE);
        let (done, finished) = sync_channel(1);
        let voice = reporter.clone();
        std::thread::Builder::new()
            .name(format!("sink {name}"))
            .spawn(move || {
                let mut failed = None;
                for m in steps {
                    match m {
                        Message::Step(rec, due) if failed.is_none() => {
                            failed = sink.record(&rec, &due).err();
                            if let (Some(e), WhenFull::Drop) = (&failed, when_full) {
                                voice.say(&format!(
                                    "failed ({e:#}); the run goes on without it (the MCAP recording is unaffected)"
                                ));
                            }
                        }
                        Message::Step(..) => {}
                        Message::Finish => break,
                    }
                }
                let result = match (failed, when_full) {
                    (Some(_), WhenFull::Drop) => Ok(()),
                    (Some(e), WhenFull::Wait) => Err(e),
                    (None, _) => sink.finish(),
                };
                let _ = done.send(result);
                // Dropping the sink may block (a viewer that never answers): the thread is
                // left to it, and the process does not wait for it at exit.
            })?;
        Ok(Detached {
            reporter,
            queue: Some(queue),
            finished,
            when_full,
            limit,
            dropped: 0,
            steps: 0,
        })
    }
}

impl Sink for Detached {
    fn record(&mut self, step: &StepRecord, due: &Due) -> anyhow::Result<()> {
        let Some(queue) = &self.queue else {
            return Ok(());
        };
        let m = Message::Step(Box::new(step.clone()), *due);
        self.steps += 1;
        let sent = match self.when_full {
            WhenFull::Wait => queue.send(m).map_err(|_| ()),
            WhenFull::Drop => match queue.try_send(m) {
                Err(TrySendError::Full(_)) => {
                    if self.dropped == 0 {
                        self.reporter.say(
                            "is not keeping up; dropping its messages (the MCAP recording is unaffected)",
                        );
                    }
                    self.dropped += 1;
                    Ok(())
                }
                other => other.map_err(|_| ()),
            },
        };
        if sent.is_err() {
            // The sink's thread ended: its error comes with `finish`.
            self.queue = None;
        }
        Ok(())
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        let deadline = Instant::now() + self.limit;
        if let Some(queue) = self.queue.take() {
            let mut m = Message::Finish;
            loop {
                match queue.try_send(m) {
                    Err(TrySendError::Full(back)) if Instant::now() < deadline => {
                        m = back;
                        std::thread::sleep(Duration::from_millis(10));
                    }
                    _ => break,
                }
            }
        }
        if self.dropped > 0 {
            self.reporter.say(&format!(
                "dropped {} of {} steps it could not keep up with",
                self.dropped, self.steps
            ));
        }
        let left = deadline.saturating_duration_since(Instant::now());
        let ended = match self.finished.recv_timeout(left) {
            Ok(result) => result,
            Err(RecvTimeoutError::Timeout) => {
                self.reporter.say(&format!(
                    "did not finish within {:.0} s; left behind (the MCAP recording is complete)",
                    self.limit.as_secs_f64()
                ));
                Ok(())
            }
            Err(RecvTimeoutError::Disconnected) => Ok(()),
        };
        match (ended, self.when_full) {
            (Err(e), WhenFull::Drop) => {
                self.reporter.say(&format!(
                    "did not close cleanly: {e:#} (the MCAP recording is unaffected)"
                ));
                Ok(())
            }
            (ended, _) => ended,
        }
    }
}
