//! The figures that summarise a run (mean thrust, power, efficiency, recoil amplitude,
//! drag, bending moment, self-propelled speed), from its steps: one computation for the
//! summary `undulate run` prints as it runs and for the table `undulate sweep collect` builds
//! from the recordings.

use crate::case::Case;
use crate::record::messages::{Beam, Drag, Loads, Recoil, Swim};
use crate::record::reader::Recording;
use anyhow::Context;
use std::collections::BTreeMap;
use std::path::Path;

/// What a summary keeps of one step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepFigures {
    pub cl: f64,
    pub ct: f64,
    pub thrust: f64,
    pub thrust_impulse: f64,
    pub power: f64,
    pub r_x: f64,
    pub r_z: f64,
    pub theta: f64,
    /// Panel solves of the step when recoil was active.
    pub solves: Option<u64>,
    /// The viscous drag, once the boundary layer exerts it.
    pub drag: Option<DragFigures>,
    /// The beam's figures, with a beam.
    pub beam: Option<BeamFigures>,
    /// The swimming figures (`/swim`), when the body swims freely.
    pub swim: Option<SwimFigures>,
}

/// The free-swimming figures of one step (`/swim`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwimFigures {
    pub speed: f64,
    /// Over the last full period (0 before one).
    pub strouhal: f64,
    pub cost_of_transport: f64,
}

/// The drag figures of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DragFigures {
    /// Drag coefficient C_D.
    pub cd: f64,
    /// Total drag force.
    pub total: f64,
    /// Stations flagged for backflow, of all stations (both sides).
    pub backflow: usize,
    pub stations: usize,
}

/// The beam figures of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamFigures {
    /// Power of the internal moment.
    pub power: f64,
    /// The largest tail value on the scale of the body's largest (0 before recoil is active).
    pub tail: f64,
    /// The largest |M(s)| along the body.
    pub max_moment: f64,
}

impl StepFigures {
    /// The figures of one step from its messages.
    pub fn new(
        loads: &Loads,
        recoil: &Recoil,
        drag: Option<&Drag>,
        beam: Option<&Beam>,
        swim: Option<&Swim>,
    ) -> Self {
        let max = |v: &[f64]| v.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
        StepFigures {
            cl: loads.cl,
            ct: loads.ct,
            thrust: loads.thrust,
            thrust_impulse: loads.thrust_impulse,
            power: loads.power,
            r_x: recoil.r_x,
            r_z: recoil.r_z,
            theta: recoil.theta,
            solves: recoil.active.then_some(recoil.evaluations),
            drag: drag.map(|d| DragFigures {
                cd: d.cd,
                total: d.total,
                backflow: d
                    .backflow_upper
                    .iter()
                    .chain(&d.backflow_lower)
                    .filter(|b| **b)
                    .count(),
                stations: 2 * d.s.len(),
            }),
            beam: beam.map(|b| {
                let tail = (b.tail_m.abs() / max(&b.m))
                    .max(b.tail_f.abs().max(b.tail_g.abs()) / max(&b.f).max(max(&b.g)));
                BeamFigures {
                    power: b.power_total,
                    tail: if recoil.active { tail } else { 0.0 },
                    max_moment: max(&b.m),
                }
            }),
            swim: swim.map(|s| SwimFigures {
                speed: s.speed,
                strouhal: s.strouhal,
                cost_of_transport: s.cost_of_transport,
            }),
        }
    }
}

/// A run's summary figures: means and amplitudes over the last period for periodic motions
/// (over the whole run otherwise).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub steps: usize,
    /// Whether the window is the last period (else the whole run).
    pub last_period: bool,
    pub mean_cl: f64,
    pub mean_ct: f64,
    /// Mean thrust from the pressure jump and suction.
    pub mean_thrust: f64,
    /// Mean thrust from the fluid impulse.
    pub mean_thrust_impulse: f64,
    /// Mean thrust from the pressure jump and suction over the period before the last, when
    /// the run has two: how far the last period's mean is from a periodic state.
    pub previous_thrust: Option<f64>,
    pub mean_power: f64,
    /// Froude efficiency: mean thrust times U over mean power, when the body does work on
    /// the fluid ([`froude_efficiency`]).
    pub efficiency: Option<f64>,
    /// Half the peak-to-peak of R_Z and Theta over the window.
    pub recoil_amplitude: f64,
    pub theta_amplitude: f64,
    /// Steps with recoil active (whole run) and their mean panel solves.
    pub recoil_steps: usize,
    pub mean_solves: f64,
    /// R_X at the end and its half range over the window.
    pub r_x_end: f64,
    pub r_x_range: f64,
    /// Mean C_D and mean drag force over the window, with the boundary layer.
    pub mean_cd: Option<f64>,
    pub mean_drag: Option<f64>,
    /// Backflow-flagged station-steps and all station-steps (whole run).
    pub backflow: (usize, usize),
    /// Largest |M| over the window, mean beam power, largest tail value after t_r.
    pub max_moment: Option<f64>,
    pub mean_beam_power: Option<f64>,
    pub beam_tail: f64,
    /// Mean swimming speed over the window (free swimming: the self-propelled speed).
    pub swim_speed: Option<f64>,
    /// The last step's swimming figures (free swimming).
    pub swim_last: Option<SwimFigures>,
}

/// The mean power below which, against the mean thrust times U, the body does no work on
/// the fluid worth the name: an efficiency above 1e6 in size is the rounding of a power that
/// is zero (a plate translating at a fixed incidence) or not work done at all.
const POWER_FLOOR: f64 = 1e-6;

/// The Froude efficiency `thrust` U / `power` (Section 2.6), or None when the body does no
/// work on the fluid: the mean power not above [`POWER_FLOOR`] |thrust| U.
pub fn froude_efficiency(thrust: f64, speed: f64, power: f64) -> Option<f64> {
    (power > POWER_FLOOR * (thrust * speed).abs()).then(|| thrust * speed / power)
}

/// The change of the mean thrust from the period before, as a fraction of the last period's,
/// above which the summary says the run is not yet periodic. A transient decaying by a factor
/// r a period leaves the last mean r / (1 - r) times its last change from the limit: 2% for
/// this change and saithe-2d's yaw transient (r = 0.8, issue 16's note). Below it the change
/// is within the scatter of one period's mean over a rolled-up wake (0.01-0.4% on saithe-2d).
pub const PERIODIC_CHANGE: f64 = 0.005;

/// The relative change of `last` from `previous`.
pub fn relative_change(last: f64, previous: f64) -> f64 {
    (last - previous) / last.abs().max(previous.abs())
}

impl Summary {
    /// The mean thrust's change from the period before the last to the last, relative, and
    /// whether that is within [`PERIODIC_CHANGE`] (None with fewer than two periods).
    pub fn periodicity(&self) -> Option<(f64, bool)> {
        let change = relative_change(self.mean_thrust, self.previous_thrust?);
        Some((change, change.abs() <= PERIODIC_CHANGE))
    }
}

/// The steps of one period of `case` (None when the motion is not periodic or the run is
/// shorter than a period).
pub fn period_steps(case: &Case, dt: f64, steps: usize) -> Option<usize> {
    case.midline()
        .period()
        .map(|p| (p / dt).round() as usize)
        .filter(|&n| n > 0 && n <= steps)
}

/// The mean of `values` (0 for none), summed in order.
fn average(values: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = values.len().max(1);
    values.sum::<f64>() / n as f64
}

/// The summary of a run of `case` with time step `dt` whose steps gave `history`.
pub fn summarise(case: &Case, dt: f64, history: &[StepFigures]) -> Summary {
    let per = period_steps(case, dt, history.len());
    let window = &history[history.len() - per.unwrap_or(history.len())..];
    let mean_in = |steps: &[StepFigures], f: fn(&StepFigures) -> f64| average(steps.iter().map(f));
    let mean = |f: fn(&StepFigures) -> f64| mean_in(window, f);
    let range = |f: fn(&StepFigures) -> f64| {
        let (lo, hi) = window
            .iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        0.5 * (hi - lo)
    };
    let some_mean = |v: Vec<f64>| (!v.is_empty()).then(|| average(v.into_iter()));
    let solves: Vec<f64> = history
        .iter()
        .filter_map(|h| h.solves)
        .map(|n| n as f64)
        .collect();
    let drags: Vec<DragFigures> = window.iter().filter_map(|h| h.drag).collect();
    let beams: Vec<BeamFigures> = window.iter().filter_map(|h| h.beam).collect();
    let (thrust, power) = (mean(|h| h.thrust), mean(|h| h.power));
    let previous_thrust = per.filter(|&n| 2 * n <= history.len()).map(|n| {
        mean_in(&history[history.len() - 2 * n..history.len() - n], |h| {
            h.thrust
        })
    });
    let swim_speed = some_mean(
        window
            .iter()
            .filter_map(|h| h.swim.map(|s| s.speed))
            .collect(),
    );
    Summary {
        steps: history.len(),
        last_period: per.is_some(),
        mean_cl: mean(|h| h.cl),
        mean_ct: mean(|h| h.ct),
        mean_thrust: thrust,
        mean_thrust_impulse: mean(|h| h.thrust_impulse),
        previous_thrust,
        mean_power: power,
        // A free run's speed is its own: the self-propelled speed over the window.
        efficiency: froude_efficiency(thrust, swim_speed.unwrap_or(case.speed()), power),
        recoil_amplitude: range(|h| h.r_z),
        theta_amplitude: range(|h| h.theta),
        recoil_steps: solves.len(),
        mean_solves: average(solves.iter().copied()),
        r_x_end: history.last().map_or(0.0, |h| h.r_x),
        r_x_range: range(|h| h.r_x),
        mean_cd: some_mean(drags.iter().map(|d| d.cd).collect()),
        mean_drag: some_mean(drags.iter().map(|d| d.total).collect()),
        backflow: history
            .iter()
            .filter_map(|h| h.drag)
            .fold((0, 0), |(b, n), d| (b + d.backflow, n + d.stations)),
        max_moment: beams.iter().map(|b| b.max_moment).reduce(f64::max),
        mean_beam_power: some_mean(beams.iter().map(|b| b.power).collect()),
        beam_tail: history
            .iter()
            .filter_map(|h| h.beam)
            .map(|b| b.tail)
            .fold(0.0, f64::max),
        swim_speed,
        swim_last: history.last().and_then(|h| h.swim),
    }
}

/// The case and summary of a recording: its steps read back from `/loads`, `/recoil`,
/// `/drag`, `/beam` and `/swim` (steps without `/loads` and `/recoil` are not counted).
pub fn from_recording(path: &Path) -> anyhow::Result<(Case, Summary)> {
    #[derive(Default)]
    struct Step {
        loads: Option<Loads>,
        recoil: Option<Recoil>,
        drag: Option<Drag>,
        beam: Option<Beam>,
        swim: Option<Swim>,
    }
    let mut steps: BTreeMap<u64, Step> = BTreeMap::new();
    let mut case_toml = None;
    let rec = Recording::open_with(path, |item| {
        use crate::record::reader::{Item, step_of};
        match item {
            Item::Metadata("case", meta) => case_toml = meta.get("toml").cloned(),
            // The data topics the figures need (the scene's and the wake are passed over).
            Item::Message {
                topic: topic @ ("/loads" | "/recoil" | "/drag" | "/beam" | "/swim"),
                data,
                json: true,
                ..
            } => {
                let s = steps.entry(step_of(data)?).or_default();
                match topic {
                    "/loads" => s.loads = Some(serde_json::from_slice(data)?),
                    "/recoil" => s.recoil = Some(serde_json::from_slice(data)?),
                    "/drag" => s.drag = Some(serde_json::from_slice(data)?),
                    "/beam" => s.beam = Some(serde_json::from_slice(data)?),
                    _ => s.swim = Some(serde_json::from_slice(data)?),
                }
            }
            _ => {}
        }
        Ok(())
    });
    rec.with_context(|| format!("reading {}", path.display()))?;
    let toml = case_toml.with_context(|| format!("{} has no case metadata", path.display()))?;
    let case =
        Case::parse(&toml, &[]).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.0))?;
    let (dt, _) = case
        .timing()
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.0))?;
    let history: Vec<StepFigures> = steps
        .values()
        .filter_map(|s| {
            Some(StepFigures::new(
                s.loads.as_ref()?,
                s.recoil.as_ref()?,
                s.drag.as_ref(),
                s.beam.as_ref(),
                s.swim.as_ref(),
            ))
        })
        .collect();
    let summary = summarise(&case, dt, &history);
    Ok((case, summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(thrust: f64) -> StepFigures {
        StepFigures {
            cl: 0.0,
            ct: 0.0,
            thrust,
            thrust_impulse: thrust,
            power: 1.0,
            r_x: 0.0,
            r_z: 0.0,
            theta: 0.0,
            solves: None,
            drag: None,
            beam: None,
            swim: None,
        }
    }

    /// The period before the last is the one the periodicity figure compares with: a thrust
    /// of 1 + 0.1 * 0.8^p in period p (0.8 the decay of saithe-2d's yaw transient).
    #[test]
    fn previous_period_mean_is_the_period_before_the_last() {
        let case = Case::load("heave-garrick", &[]).unwrap();
        let (dt, _) = case.timing().unwrap();
        let per = period_steps(&case, dt, usize::MAX).unwrap();
        let at = |p: usize| 1.0 + 0.1 * 0.8f64.powi(p as i32);
        let history: Vec<StepFigures> = (0..3 * per).map(|i| step(at(i / per))).collect();
        let sum = summarise(&case, dt, &history);
        let previous = sum.previous_thrust.unwrap();
        assert!((sum.mean_thrust - at(2)).abs() < 1e-13);
        assert!((previous - at(1)).abs() < 1e-13);
        let change = relative_change(sum.mean_thrust, previous);
        assert!((change + 0.016 / at(1)).abs() < 1e-12);
        // Shorter than two periods: no figure.
        let short = summarise(&case, dt, &history[..per + per / 2]);
        assert_eq!(short.previous_thrust, None);
    }

    /// A swimming body's efficiency is thrust U over power; a plate translating at a fixed
    /// incidence does no work (its power is the rounding of zero), and a body the fluid works
    /// on has no Froude efficiency either.
    #[test]
    fn efficiency_only_where_the_body_does_work() {
        assert_eq!(froude_efficiency(0.004, 3.0, 0.04), Some(0.3));
        assert_eq!(froude_efficiency(-0.001, 3.0, 0.04), Some(-0.075));
        assert_eq!(froude_efficiency(-0.0036, 1.0, -2e-19), None);
        assert_eq!(froude_efficiency(-0.0036, 1.0, 3e-19), None);
        assert_eq!(froude_efficiency(0.004, 3.0, -0.01), None);
    }
}
