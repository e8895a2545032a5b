//! The lattice at large aspect ratio against the 2D panels (Section 4.6.1; spec section 8,
//! criteria 11, 14 and 15): `waving3d-ar20` (Table 4.1 at AR 20, 60 x 20 rings on the half
//! span, dt 0.02) against its 2D control, `saithe-2d` at Table 4.1's amplitudes (a tenth of
//! Table 3.2's) with N 100 uniform panels, like the lattice's chord, and dt 0.01, every
//! quantity per unit span: the 3D loads and M_b are the whole body's over the span
//! 2 l_Y = 20, the 2D ones per unit span.

use super::anchors::Anchor;
use crate::case::Case;
use crate::record::StepRecord;
use crate::sim::run_collect;

/// The 3D case and the overrides that make `saithe-2d` its 2D control.
pub const CASE_3D: &str = "waving3d-ar20";
pub const CONTROL_2D: [&str; 5] = [
    "motion.A=0.005",
    "motion.B=0.012",
    "body.N=100",
    "body.panelling=uniform",
    "time.steps_per_period=80",
];

/// The two cases, both `periods` long with the recoil from t_r = 1.25 T or none, both
/// further overridden by `set`.
pub fn cases(periods: f64, recoil: bool, set: &[String]) -> (Case, Case) {
    let mut three = vec![
        format!("time.periods={periods}"),
        format!("recoil.enabled={recoil}"),
        "recoil.t_r_over_T=1.25".to_string(),
    ];
    three.extend(set.iter().cloned());
    let mut two: Vec<String> = CONTROL_2D.iter().map(|s| s.to_string()).collect();
    two.extend(three.iter().cloned());
    let c3 = Case::load(CASE_3D, &three).expect("built-in case");
    let c2 = Case::load("saithe-2d", &two).expect("built-in case");
    (c3, c2)
}

/// The runs of a 3D case and its 2D control, with the 3D span.
pub struct Pair {
    pub span: f64,
    /// Recorded steps of the last period, the 2D run's at the 3D run's times.
    pub three: Vec<StepRecord>,
    pub two: Vec<StepRecord>,
}

impl Pair {
    pub fn run(c3: &Case, c2: &Case) -> Self {
        let r3 = run_collect(c3).expect("runs");
        Self::of(c3, c2, &r3, &run_collect(c2).expect("runs"))
    }

    /// The pair of the runs `r3` of `c3` and `r2` of `c2`.
    pub fn of(c3: &Case, c2: &Case, r3: &[StepRecord], r2: &[StepRecord]) -> Self {
        let span = c3.flow.aspect_ratio.expect("a lattice case") * c3.body.l;
        let period = c3.midline().period().expect("periodic");
        let (dt3, _) = c3.timing().expect("valid");
        let (dt2, _) = c2.timing().expect("valid");
        let per = (period / dt3).round() as usize;
        let three = r3[r3.len() - per..].to_vec();
        let two: Vec<StepRecord> = three
            .iter()
            .map(|a| {
                let k = (a.t() / dt2).round() as u64;
                let b = r2
                    .iter()
                    .find(|b| b.step() == k)
                    .expect("the 2D run is as long");
                assert!(
                    (a.t() - b.t()).abs() < 1e-9 * period,
                    "times {} {}",
                    a.t(),
                    b.t()
                );
                b.clone()
            })
            .collect();
        Pair { span, three, two }
    }

    /// The largest difference, over the last period, between the 3D centre strip's pressure
    /// jump and the 2D panels' (linear between the 2D collocation points) at the 3D
    /// collocation points, on the period's peak |dp| of the 2D plate.
    pub fn centreline_dp(&self) -> f64 {
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        for (a, b) in self.three.iter().zip(&self.two) {
            let ns = a.loads.ring_dp.len() / a.loads.sc.len();
            for (i, &s) in a.loads.sc.iter().enumerate() {
                let d2 = linear(&b.loads.sc, &b.loads.dp, s);
                worst = worst.max((a.loads.ring_dp[i * ns] - d2).abs());
            }
            peak = b.loads.dp.iter().fold(peak, |m, d| m.max(d.abs()));
        }
        worst / peak
    }

    /// The rms over the last period of the difference between the 3D per-span and the 2D
    /// values of `f`, on the 2D peak |f|.
    pub fn rms_on_peak(&self, f: fn(&StepRecord) -> f64) -> f64 {
        let n = self.three.len() as f64;
        let ms = self
            .three
            .iter()
            .zip(&self.two)
            .map(|(a, b)| (f(a) / self.span - f(b)).powi(2))
            .sum::<f64>()
            / n;
        let peak = self.two.iter().map(|b| f(b).abs()).fold(0.0, f64::max);
        ms.sqrt() / peak
    }

    /// Means over the last period of `f`: 3D per span and 2D.
    pub fn means(&self, f: fn(&StepRecord) -> f64) -> (f64, f64) {
        let n = self.three.len() as f64;
        (
            self.three.iter().map(f).sum::<f64>() / n / self.span,
            self.two.iter().map(f).sum::<f64>() / n,
        )
    }

    /// Half the peak-to-peak swing over the last period of `f`: 3D and 2D.
    pub fn amplitudes(&self, f: fn(&StepRecord) -> f64) -> (f64, f64) {
        let swing = |r: &[StepRecord]| {
            let (lo, hi) = r
                .iter()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            0.5 * (hi - lo)
        };
        (swing(&self.three), swing(&self.two))
    }
}

/// y at x, linear between the tabulated points (held at the ends).
fn linear(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let k = xs.partition_point(|&v| v <= x).clamp(1, xs.len() - 1);
    let f = ((x - xs[k - 1]) / (xs[k] - xs[k - 1])).clamp(0.0, 1.0);
    ys[k - 1] + f * (ys[k] - ys[k - 1])
}

/// Lateral force with the body's inertia, the recoil's Z residual (Fig. 4.9a).
pub fn side_with_inertia(r: &StepRecord) -> f64 {
    r.loads.lift - r.loads.inertia_z
}

/// Moment about the mean nose with the body's inertia (Fig. 4.9b).
pub fn moment_with_inertia(r: &StepRecord) -> f64 {
    r.loads.moment - r.loads.inertia_moment
}

/// Criterion 11 (Figs. 4.7-4.9): the centreline dp within 5% of the peak |dp|, sideforce and
/// moment with inertia per span within 5% rms of their peaks, mean thrust per span within
/// 10%, over the last of 3 periods without recoil, frozen wake (small amplitude).
pub fn against_2d() -> Vec<Anchor> {
    let (c3, c2) = cases(3.0, false, &[]);
    let pair = Pair::run(&c3, &c2);
    let dp = pair.centreline_dp();
    let side = pair.rms_on_peak(side_with_inertia);
    let moment = pair.rms_on_peak(moment_with_inertia);
    let (t3, t2) = pair.means(|r| r.loads.thrust);
    vec![
        Anchor::new(
            "waving3d-ar20: centre strip dp against 2D, max diff / peak |dp|",
            0.0,
            dp,
            dp,
            0.05,
        ),
        Anchor::new(
            "waving3d-ar20: sideforce + inertia per span against 2D, rms / peak",
            0.0,
            side,
            side,
            0.05,
        ),
        Anchor::new(
            "waving3d-ar20: moment + inertia per span against 2D, rms / peak",
            0.0,
            moment,
            moment,
            0.05,
        ),
        Anchor::relative(
            "waving3d-ar20: mean thrust per span against 2D",
            t2,
            t3,
            0.10,
        ),
    ]
}
