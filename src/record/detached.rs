//! A sink on a thread of its own behind a bounded queue, so that a viewer can never hold the
//! run: a slow one costs dropped viewer messages (counted, one warning), a silent one a
//! warning at the end after a time limit; neither slows the solver nor touches the MCAP.

use super::{Due, Sink, StepRecord};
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
    /// Wait (a file: every step must reach it).
    Wait,
    /// Drop the step for this sink (a live viewer).
    Drop,
}

pub struct Detached {
    name: String,
    queue: Option<SyncSender<Message>>,
    finished: Receiver<anyhow::Result<()>>,
    when_full: WhenFull,
    limit: Duration,
    dropped: u64,
}

impl Detached {
    /// Runs `sink` on its own thread; `finish` waits at most `limit` for it to close.
    pub fn new(
        name: &str,
        mut sink: Box<dyn Sink + Send>,
        when_full: WhenFull,
        limit: Duration,
    ) -> anyhow::Result<Self> {
        let (queue, steps) = sync_channel::<Message>(QUEUE);
        let (done, finished) = sync_channel(1);
        std::thread::Builder::new()
            .name(format!("sink {name}"))
            .spawn(move || {
                let mut failed = None;
                for m in steps {
                    match m {
                        Message::Step(rec, due) if failed.is_none() => {
                            failed = sink.record(&rec, &due).err();
                        }
                        Message::Step(..) => {}
                        Message::Finish => break,
                    }
                }
                let result = match failed {
                    Some(e) => Err(e),
                    None => sink.finish(),
                };
                let _ = done.send(result);
                // Dropping the sink may block (a viewer that never answers): the thread is
                // left to it, and the process does not wait for it at exit.
            })?;
        Ok(Detached {
            name: name.into(),
            queue: Some(queue),
            finished,
            when_full,
            limit,
            dropped: 0,
        })
    }

    /// Steps dropped because the sink could not keep up.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}

impl Sink for Detached {
    fn record(&mut self, step: &StepRecord, due: &Due) -> anyhow::Result<()> {
        let Some(queue) = &self.queue else {
            return Ok(());
        };
        let m = Message::Step(Box::new(step.clone()), *due);
        let sent = match self.when_full {
            WhenFull::Wait => queue.send(m).map_err(|_| ()),
            WhenFull::Drop => match queue.try_send(m) {
                Err(TrySendError::Full(_)) => {
                    if self.dropped == 0 {
                        eprintln!(
                            "warning: {} is not keeping up; dropping its messages (the MCAP recording is unaffected)",
                            self.name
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
            eprintln!(
                "warning: {} dropped {} steps it could not keep up with",
                self.name, self.dropped
            );
        }
        let left = deadline.saturating_duration_since(Instant::now());
        match self.finished.recv_timeout(left) {
            Ok(result) => result,
            Err(RecvTimeoutError::Timeout) => {
                eprintln!(
                    "warning: {} did not finish within {:.0} s; left behind (the MCAP recording is complete)",
                    self.name,
                    self.limit.as_secs_f64()
                );
                Ok(())
            }
            Err(RecvTimeoutError::Disconnected) => Ok(()),
        }
    }
}
