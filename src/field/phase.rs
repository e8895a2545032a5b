//! Tail-beat phase (spec piv.md 3.5): zero up-crossings of the tail's lateral position about
//! its mean, interpolated linearly between samples; phase 2 pi (t - t_k) / (t_{k+1} - t_k).

use anyhow::bail;
use std::f64::consts::TAU;

/// Times at which `z(t) - mean(z)` crosses zero upwards, by linear interpolation.
pub fn up_crossings(t: &[f64], z: &[f64]) -> Vec<f64> {
    let mean = z.iter().sum::<f64>() / z.len().max(1) as f64;
    t.windows(2)
        .zip(z.windows(2))
        .filter_map(|(t, z)| {
            let (a, b) = (z[0] - mean, z[1] - mean);
            (a < 0.0 && b >= 0.0).then(|| t[0] + (t[1] - t[0]) * a / (a - b))
        })
        .collect()
}

/// Phase in [0, 2 pi) of each time, from the up-crossings around it (None outside the
/// complete cycles).
pub fn phase_of(crossings: &[f64], t: f64) -> Option<f64> {
    crossings
        .windows(2)
        .find(|c| t >= c[0] && t < c[1])
        .map(|c| TAU * (t - c[0]) / (c[1] - c[0]))
}

/// The time at `phase` (radians) in complete cycle `cycle` (0 the first; None the last) of
/// the signal `z(t)`.
pub fn time_at_phase(
    t: &[f64],
    z: &[f64],
    phase: f64,
    cycle: Option<usize>,
) -> anyhow::Result<f64> {
    if !(0.0..TAU).contains(&phase) {
        bail!("--phase {phase}: allowed range is [0, 2 pi) radians");
    }
    let crossings = up_crossings(t, z);
    let cycles = crossings.len().saturating_sub(1);
    if cycles == 0 {
        bail!(
            "the tail completes no whole beat in the recording (need two up-crossings, found {})",
            crossings.len()
        );
    }
    let k = cycle.unwrap_or(cycles - 1);
    if k >= cycles {
        bail!(
            "--cycle {k}: the recording has {cycles} complete cycles (0..={})",
            cycles - 1
        );
    }
    Ok(crossings[k] + phase / TAU * (crossings[k + 1] - crossings[k]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sampled sine: the up-crossings fall at whole periods to interpolation accuracy, and
    /// a phase maps back to its time.
    #[test]
    fn sine_crossings_and_phase() {
        let period = 0.7;
        // Five whole periods, 100 samples each: the discrete mean is the offset exactly.
        let t: Vec<f64> = (0..500)
            .map(|i| 0.013 + i as f64 * period / 100.0)
            .collect();
        let z: Vec<f64> = t.iter().map(|t| 0.3 + (TAU * t / period).sin()).collect();
        let c = up_crossings(&t, &z);
        for (k, c) in c.iter().enumerate() {
            let exact = (k + 1) as f64 * period;
            assert!(
                (c - exact).abs() < 1e-6 * period,
                "crossing {k}: {c} vs {exact}"
            );
        }
        let at = time_at_phase(&t, &z, 0.5 * std::f64::consts::PI, Some(1)).unwrap();
        assert!((at - 2.25 * period).abs() < 1e-6, "{at}");
        assert!((phase_of(&c, at).unwrap() - 0.5 * std::f64::consts::PI).abs() < 1e-12);
        assert!(time_at_phase(&t, &z, 7.0, None).is_err());
        assert!(time_at_phase(&t, &z, 1.0, Some(99)).is_err());
    }
}
