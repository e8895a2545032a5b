//! The flow at one recorded step, rebuilt from the recording alone (spec piv.md 3.1): bound
//! vortices at the panels' quarter chords with `/loads.gamma`, the free vortices of `/wake`,
//! the kernel, speed and length of the case in the file's metadata.

use crate::Vec2;
use crate::case::{Case, FlowKind};
use crate::flow::kernel::Kernel;
use crate::record::messages::{Body, Loads, Recoil, Wake};
use crate::record::reader::{Item, Recording, step_of};
use anyhow::{Context, bail};

/// Which recorded step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepSelector {
    /// The last step that has the field.
    Last,
    /// Step number (1 for the first solved step).
    Step(u64),
    /// The step nearest to time t.
    Time(f64),
    /// The step nearest to tail-beat phase `phase` (radians, 0 at the tail's up-crossing) in
    /// cycle `cycle` (0 the first complete one; None the last complete one).
    Phase { phase: f64, cycle: Option<usize> },
    /// The step nearest to tail-beat phase `phase` in the complete cycle `back` cycles before
    /// the last (0 the last), for averaging the model over its last cycles (spec 3.5).
    RecentPhase { phase: f64, back: usize },
}

/// Everything the field at one step depends on.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub step: u64,
    pub t: f64,
    pub case: Case,
    pub kernel: Kernel,
    pub body: Body,
    pub loads: Loads,
    pub wake: Wake,
    /// Recoil frame at this step, if the recording has `/recoil` there.
    pub recoil: Option<Recoil>,
    /// Bound vortex positions, quarter chord of each panel (as `BodyGeometry::new` places them).
    pub bound_at: Vec<Vec2>,
    pub wake_at: Vec<Vec2>,
}

/// Per recorded step: its time, which of the needed topics it has, the tail's lateral
/// position.
#[derive(Clone, Copy, Debug, Default)]
struct StepIndex {
    step: u64,
    t: f64,
    body: bool,
    loads: bool,
    wake: bool,
    tail_z: f64,
}

impl StepIndex {
    fn complete(&self) -> bool {
        self.body && self.loads && self.wake
    }
}

impl Snapshot {
    /// The case a recording was made with (its `case` metadata).
    pub fn case_of(rec: &Recording) -> anyhow::Result<Case> {
        let meta = rec.metadata()?;
        Self::case_from(
            meta.get("case")
                .and_then(|m| m.get("toml"))
                .map(String::as_str),
        )
    }

    /// The case from the text of its `case` metadata record.
    fn case_from(toml: Option<&str>) -> anyhow::Result<Case> {
        let toml =
            toml.context("the recording has no `case` metadata (not written by undulate run)")?;
        Ok(Case::parse(toml, &[])?)
    }

    /// The step of `rec` chosen by `which`, which must have `/body`, `/loads` and `/wake`.
    pub fn from_recording(rec: &Recording, which: StepSelector) -> anyhow::Result<Snapshot> {
        let mut one = Self::from_recording_many(rec, &[which])?;
        Ok(one.pop().expect("one selector, one snapshot"))
    }

    /// The step of the recording at `path` chosen by `which`, verified and read in one walk
    /// of the file; a phase takes a second walk (the tail track comes first).
    pub fn open(path: &std::path::Path, which: StepSelector) -> anyhow::Result<Snapshot> {
        if matches!(
            which,
            StepSelector::Phase { .. } | StepSelector::RecentPhase { .. }
        ) {
            return Self::from_recording(&Recording::open(path)?, which);
        }
        let mut ix = Indexer::new(false);
        let mut reading = Held::default();
        let mut kept: Option<Held> = None;
        // The first complete step nearest in time wins, as in `choose`.
        let mut consider = |h: Held| {
            if !h.complete() {
                return;
            }
            let better = match (which, &kept) {
                (StepSelector::Step(n), _) => h.step == n,
                (StepSelector::Time(t), Some(k)) => (h.t - t).abs() < (k.t - t).abs(),
                _ => true,
            };
            if better {
                kept = Some(h);
            }
        };
        Recording::open_with(path, |item| {
            ix.see(&item)?;
            let Item::Message {
                topic,
                data,
                log_time,
                ..
            } = item
            else {
                return Ok(());
            };
            if !matches!(topic, "/body" | "/loads" | "/wake" | "/recoil") {
                return Ok(());
            }
            let step = step_of(data)?;
            if step != reading.step {
                consider(std::mem::replace(
                    &mut reading,
                    Held {
                        step,
                        t: log_time as f64 * 1e-9,
                        ..Default::default()
                    },
                ));
            }
            if !matches!(which, StepSelector::Step(n) if n != step) {
                reading.messages.push((topic.to_string(), data.to_vec()));
            }
            Ok(())
        })?;
        consider(reading);
        let case = Self::flow_case(Self::case_from(ix.toml.as_deref())?)?;
        let step = Self::choose(&ix.index, which)?;
        let held = kept
            .filter(|h| h.step == step)
            .with_context(|| format!("step {step} vanished from the recording"))?;
        held.assemble(&case)
    }

    /// The steps of `rec` chosen by each of `which`, in that order, from one index walk and
    /// one read of the chosen steps' messages.
    pub fn from_recording_many(
        rec: &Recording,
        which: &[StepSelector],
    ) -> anyhow::Result<Vec<Snapshot>> {
        let phase = which.iter().any(|w| {
            matches!(
                w,
                StepSelector::Phase { .. } | StepSelector::RecentPhase { .. }
            )
        });
        let (index, toml) = Self::index(rec, phase)?;
        let case = Self::flow_case(Self::case_from(toml.as_deref())?)?;
        let steps = which
            .iter()
            .map(|&w| Self::choose(&index, w))
            .collect::<anyhow::Result<Vec<u64>>>()?;
        let wanted: std::collections::BTreeSet<u64> = steps.iter().copied().collect();
        let mut found = std::collections::BTreeMap::new();
        Self::scan(
            rec,
            &case,
            |n| wanted.contains(&n),
            |snap| {
                found.insert(snap.step, snap);
                Ok(())
            },
        )?;
        steps
            .iter()
            .map(|step| {
                found
                    .get(step)
                    .cloned()
                    .with_context(|| format!("step {step} vanished from the recording"))
            })
            .collect()
    }

    /// Calls `f` with every step of `rec` that has `/body`, `/loads` and `/wake`, in order,
    /// reading the messages once.
    pub fn each(
        rec: &Recording,
        f: impl FnMut(Snapshot) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let case = Self::flow_case(Self::case_of(rec)?)?;
        Self::scan(rec, &case, |_| true, f)
    }

    /// The case of a recording whose model has a flow field.
    fn flow_case(case: Case) -> anyhow::Result<Case> {
        if case.flow.model != FlowKind::Panels {
            bail!(
                "the {:?} model has no vortex wake: its recordings hold no flow field",
                case.flow.model
            );
        }
        Ok(case)
    }

    /// One pass over the messages, grouping those of the steps `wanted` accepts.
    fn scan(
        rec: &Recording,
        case: &Case,
        wanted: impl Fn(u64) -> bool,
        mut f: impl FnMut(Snapshot) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        #[derive(Default)]
        struct Parts {
            step: u64,
            body: Option<Body>,
            loads: Option<Loads>,
            wake: Option<Wake>,
            recoil: Option<Recoil>,
        }
        let mut parts = Parts::default();
        let mut flush = |parts: Parts| -> anyhow::Result<()> {
            if let (Some(body), Some(loads), Some(wake)) = (parts.body, parts.loads, parts.wake) {
                f(Self::assemble(
                    case,
                    parts.step,
                    body,
                    loads,
                    wake,
                    parts.recoil,
                )?)?;
            }
            Ok(())
        };
        rec.for_each(|item| {
            let Item::Message { topic, data, .. } = item else {
                return Ok(());
            };
            if !matches!(topic, "/body" | "/loads" | "/wake" | "/recoil") {
                return Ok(());
            }
            let step = step_of(data)?;
            if !wanted(step) {
                return Ok(());
            }
            if step != parts.step {
                flush(std::mem::replace(
                    &mut parts,
                    Parts {
                        step,
                        ..Default::default()
                    },
                ))?;
            }
            match topic {
                "/body" => parts.body = Some(serde_json::from_slice(data)?),
                "/loads" => parts.loads = Some(serde_json::from_slice(data)?),
                "/wake" => parts.wake = Some(serde_json::from_slice(data)?),
                _ => parts.recoil = Some(serde_json::from_slice(data)?),
            }
            Ok(())
        })?;
        flush(parts)
    }

    fn assemble(
        case: &Case,
        step: u64,
        body: Body,
        loads: Loads,
        wake: Wake,
        recoil: Option<Recoil>,
    ) -> anyhow::Result<Snapshot> {
        if body.n_span > 0 {
            bail!(
                "step {step}: the recording is of a 3D body (vortex-ring lattice), whose field \
                 is not reconstructed from recordings (point vortices in the X-Z plane only)"
            );
        }
        if body.x.len() != loads.gamma.len() + 1 {
            bail!(
                "step {step}: /body has {} nodes but /loads {} bound vortices",
                body.x.len(),
                loads.gamma.len()
            );
        }
        let node = |i: usize| Vec2::new(body.x[i], body.z[i]);
        let bound_at = (0..loads.gamma.len())
            .map(|j| node(j) + 0.25 * (node(j + 1) - node(j)))
            .collect();
        let wake_at = wake
            .x
            .iter()
            .zip(&wake.z)
            .map(|(&x, &z)| Vec2::new(x, z))
            .collect();
        Ok(Snapshot {
            step,
            t: body.t,
            kernel: case.kernel(),
            case: case.clone(),
            body,
            loads,
            wake,
            recoil,
            bound_at,
            wake_at,
        })
    }

    /// Steps of the recording with their times and, when `tail` is asked for, the tail's
    /// lateral position (see [`Indexer`]); the `case` metadata's text, from the same walk.
    fn index(rec: &Recording, tail: bool) -> anyhow::Result<(Vec<StepIndex>, Option<String>)> {
        let mut ix = Indexer::new(tail);
        rec.for_each(|item| ix.see(&item))?;
        Ok((ix.index, ix.toml))
    }

    /// The recorded step `which` names (spec 3.5: nearest step in time; phase from the
    /// tail's up-crossings).
    fn choose(index: &[StepIndex], which: StepSelector) -> anyhow::Result<u64> {
        let usable: Vec<&StepIndex> = index.iter().filter(|s| s.complete()).collect();
        let Some(last) = usable.last() else {
            bail!(
                "no step of the recording has /body, /loads and /wake together (see [output] *_every)"
            );
        };
        let nearest = |t: f64| {
            usable
                .iter()
                .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
                .map(|s| s.step)
                .expect("not empty")
        };
        match which {
            StepSelector::Step(n) => {
                if usable.iter().any(|s| s.step == n) {
                    Ok(n)
                } else {
                    bail!(
                        "--step {n}: the recording has /body, /loads and /wake together at steps {}..={} every {} (nearest: {})",
                        usable[0].step,
                        last.step,
                        usable.get(1).map_or(1, |s| s.step - usable[0].step),
                        nearest(n as f64 * (last.t / last.step as f64))
                    )
                }
            }
            StepSelector::Last => Ok(last.step),
            StepSelector::Time(t) => Ok(nearest(t)),
            StepSelector::Phase { phase, cycle } => {
                let (times, z) = tail_track(index);
                let t = crate::piv::phase::time_at_phase(&times, &z, phase, cycle)
                    .map_err(anyhow::Error::msg)?;
                Ok(nearest(t))
            }
            StepSelector::RecentPhase { phase, back } => {
                let (times, z) = tail_track(index);
                let cycles = crate::piv::phase::up_crossings(&times, &z)
                    .len()
                    .saturating_sub(1);
                if back >= cycles {
                    bail!(
                        "--model-cycles: the recording has {cycles} complete tail-beat cycles (allowed 1..={cycles})"
                    );
                }
                let t =
                    crate::piv::phase::time_at_phase(&times, &z, phase, Some(cycles - 1 - back))
                        .map_err(anyhow::Error::msg)?;
                Ok(nearest(t))
            }
        }
    }
}

/// Builds the step index item by item on a walk of a recording: each step's time (from the
/// messages' log times), which of the needed topics it has and, when `tail` is asked for
/// (phase selection), the tail's lateral position, the only reason to parse a whole `/body`
/// message here; and the `case` metadata's text.
struct Indexer {
    tail: bool,
    index: Vec<StepIndex>,
    toml: Option<String>,
}

impl Indexer {
    fn new(tail: bool) -> Self {
        Indexer {
            tail,
            index: Vec::new(),
            toml: None,
        }
    }

    fn see(&mut self, item: &Item) -> anyhow::Result<()> {
        #[derive(serde::Deserialize)]
        struct Lateral {
            z: Vec<f64>,
        }
        let &Item::Message {
            topic,
            data,
            log_time,
            ..
        } = item
        else {
            if let Item::Metadata("case", meta) = item {
                self.toml = meta.get("toml").cloned();
            }
            return Ok(());
        };
        if !matches!(topic, "/body" | "/loads" | "/wake") {
            return Ok(());
        }
        let step = step_of(data)?;
        if self.index.last().is_none_or(|s| s.step != step) {
            self.index.push(StepIndex {
                step,
                t: log_time as f64 * 1e-9,
                ..Default::default()
            });
        }
        let entry = self.index.last_mut().expect("pushed");
        match topic {
            "/body" => {
                entry.body = true;
                if self.tail {
                    let z = serde_json::from_slice::<Lateral>(data)?.z;
                    entry.tail_z = z.last().copied().unwrap_or(0.0);
                }
            }
            "/loads" => entry.loads = true,
            _ => entry.wake = true,
        }
        Ok(())
    }
}

/// The raw messages of one step, held on a walk until it is known whether it is the one.
#[derive(Default)]
struct Held {
    step: u64,
    t: f64,
    messages: Vec<(String, Vec<u8>)>,
}

impl Held {
    fn has(&self, topic: &str) -> bool {
        self.messages.iter().any(|(t, _)| t == topic)
    }

    fn complete(&self) -> bool {
        ["/body", "/loads", "/wake"].iter().all(|t| self.has(t))
    }

    fn assemble(self, case: &Case) -> anyhow::Result<Snapshot> {
        let find = |topic: &str| self.messages.iter().find(|(t, _)| t == topic).map(|m| &m.1);
        let body = serde_json::from_slice(find("/body").context("no /body")?)?;
        let loads = serde_json::from_slice(find("/loads").context("no /loads")?)?;
        let wake = serde_json::from_slice(find("/wake").context("no /wake")?)?;
        let recoil = find("/recoil")
            .map(|d| serde_json::from_slice(d))
            .transpose()?;
        Snapshot::assemble(case, self.step, body, loads, wake, recoil)
    }
}

/// Times and tail lateral positions of the steps with a `/body`.
fn tail_track(index: &[StepIndex]) -> (Vec<f64>, Vec<f64>) {
    index
        .iter()
        .filter(|s| s.body)
        .map(|s| (s.t, s.tail_z))
        .unzip()
}
