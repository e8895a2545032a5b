//! Tail-beat phase from zero up-crossings and phase averaging of several fields (spec piv.md 3.5).

use crate::piv::grid::{Grid, GridMismatch, VectorField};
use std::f64::consts::TAU;

/// Default minimum number of valid samples per node and bin (spec 3.5).
pub const N_MIN: usize = 3;

/// Zero up-crossing times of z(t) − mean z, by linear interpolation between samples (spec 3.5).
pub fn up_crossings(t: &[f64], z: &[f64]) -> Vec<f64> {
    let n = t.len().min(z.len());
    if n < 2 {
        return Vec::new();
    }
    let mean = z[..n].iter().sum::<f64>() / n as f64;
    (0..n - 1)
        .filter_map(|i| {
            let (a, b) = (z[i] - mean, z[i + 1] - mean);
            (a < 0.0 && b >= 0.0).then(|| t[i] + (t[i + 1] - t[i]) * (-a) / (b - a))
        })
        .collect()
}

/// Cycle k [t_k, t_{k+1}) of the crossings; None selects the last complete cycle (spec 3.5, `--cycle`).
pub fn cycle(crossings: &[f64], k: Option<usize>) -> Option<(f64, f64)> {
    let k = k.or(crossings.len().checked_sub(2))?;
    Some((*crossings.get(k)?, *crossings.get(k + 1)?))
}

/// Phase φ = 2π (t − t_k)/(t_{k+1} − t_k) ∈ [0, 2π) in the cycle containing t; None outside the crossings (spec 3.5).
pub fn phase_at(crossings: &[f64], t: f64) -> Option<f64> {
    let k = crossings.partition_point(|&c| c <= t).checked_sub(1)?;
    let (t0, t1) = cycle(crossings, Some(k))?;
    Some(TAU * (t - t0) / (t1 - t0))
}

/// The time at `phase` (radians) in complete cycle `cycle` (0 the first; None the last) of
/// the signal z(t) (spec 3.5, `--phase`, `--cycle`).
pub fn time_at_phase(
    t: &[f64],
    z: &[f64],
    phase: f64,
    cycle_k: Option<usize>,
) -> Result<f64, String> {
    if !(0.0..TAU).contains(&phase) {
        return Err(format!(
            "--phase {:.6}: allowed range is [0, 360) degrees",
            phase.to_degrees()
        ));
    }
    let crossings = up_crossings(t, z);
    let cycles = crossings.len().saturating_sub(1);
    let (t0, t1) = cycle(&crossings, cycle_k).ok_or_else(|| match cycle_k {
        Some(k) if cycles > 0 => format!(
            "--cycle {k}: the recording has {cycles} complete tail-beat cycles (0..={})",
            cycles - 1
        ),
        _ => format!(
            "the tail completes no whole beat in the recording (need two up-crossings, found {})",
            crossings.len()
        ),
    })?;
    Ok(t0 + phase / TAU * (t1 - t0))
}

/// Bin index of a phase among `bins` equal bins starting at φ = 0 (spec 3.5, `--phase-bins`).
pub fn bin_of(phase: f64, bins: usize) -> usize {
    let b = (phase.rem_euclid(TAU) / TAU * bins as f64).floor() as usize;
    b.min(bins - 1)
}

/// One phase bin: per-node mean (invalid where n_b < n_min), population std and count n_b (spec 3.5).
#[derive(Clone, Debug)]
pub struct PhaseBin {
    pub mean: VectorField,
    pub std_u: Vec<f64>,
    pub std_v: Vec<f64>,
    pub count: Vec<usize>,
}

/// Phase-averages frames given as (φ, field) into `bins` bins; all fields must share a grid (spec 3.5).
pub fn phase_average(
    frames: &[(f64, &VectorField)],
    bins: usize,
    n_min: usize,
) -> Result<Vec<PhaseBin>, GridMismatch> {
    let Some((_, first)) = frames.first() else {
        return Ok(Vec::new());
    };
    let grid = &first.grid;
    if frames.iter().any(|(_, f)| f.grid != *grid) {
        return Err(GridMismatch);
    }
    Ok((0..bins)
        .map(|b| {
            let members: Vec<&VectorField> = frames
                .iter()
                .filter(|(phi, _)| bin_of(*phi, bins) == b)
                .map(|(_, f)| *f)
                .collect();
            average(grid, &members, n_min)
        })
        .collect())
}

fn average(grid: &Grid, members: &[&VectorField], n_min: usize) -> PhaseBin {
    let n = grid.len();
    let mut bin = PhaseBin {
        mean: VectorField {
            grid: grid.clone(),
            u: vec![0.0; n],
            v: vec![0.0; n],
            valid: vec![false; n],
        },
        std_u: vec![0.0; n],
        std_v: vec![0.0; n],
        count: vec![0; n],
    };
    for k in 0..n {
        let samples: Vec<[f64; 2]> = members
            .iter()
            .filter(|f| f.valid[k])
            .map(|f| f.q(k))
            .collect();
        let (mu, su) = mean_std(samples.iter().map(|q| q[0]));
        let (mv, sv) = mean_std(samples.iter().map(|q| q[1]));
        bin.count[k] = samples.len();
        if samples.len() >= n_min.max(1) {
            (bin.mean.u[k], bin.mean.v[k], bin.mean.valid[k]) = (mu, mv, true);
            (bin.std_u[k], bin.std_v[k]) = (su, sv);
        }
    }
    bin
}

/// Mean and population standard deviation (0, 0 when empty).
fn mean_std(xs: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = xs.clone().count();
    if n == 0 {
        return (0.0, 0.0);
    }
    let mean = xs.clone().sum::<f64>() / n as f64;
    let var = xs.map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
    (mean, var.sqrt())
}

/// Variability rms(|std|)/rms(|mean|) over the valid nodes of a bin; None if undefined (spec 3.5).
pub fn variability(bin: &PhaseBin) -> Option<f64> {
    let nodes: Vec<usize> = (0..bin.count.len())
        .filter(|&k| bin.mean.valid[k])
        .collect();
    let ss = |a: &[f64], b: &[f64]| {
        nodes
            .iter()
            .map(|&k| a[k] * a[k] + b[k] * b[k])
            .sum::<f64>()
    };
    let den = ss(&bin.mean.u, &bin.mean.v);
    (den > 0.0).then(|| (ss(&bin.std_u, &bin.std_v) / den).sqrt())
}
