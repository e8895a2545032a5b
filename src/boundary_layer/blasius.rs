//! The Blasius boundary layer, f''' + f f''/2 = 0, f(0) = f'(0) = 0, f'(inf) = 1 (eqs
//! 5.35-5.38), by shooting on f''(0) with fourth-order Runge-Kutta.

/// The solution tabulated on a uniform eta grid.
#[derive(Clone, Debug)]
pub struct Blasius {
    /// f''(0), the wall shear (0.332057...).
    pub fpp0: f64,
    d_eta: f64,
    /// (f, f', f'') at eta = i d_eta.
    table: Vec<[f64; 3]>,
}

/// Edge of the integration: f' is 1 to 1e-15 well before it.
const ETA_MAX: f64 = 12.0;
const STEPS: usize = 12_000;

fn rhs(y: [f64; 3]) -> [f64; 3] {
    [y[1], y[2], -0.5 * y[0] * y[2]]
}

/// Integrates from the wall with f''(0) = `fpp0`; returns the table.
fn integrate(fpp0: f64) -> Vec<[f64; 3]> {
    let h = ETA_MAX / STEPS as f64;
    let mut y = [0.0, 0.0, fpp0];
    let mut out = Vec::with_capacity(STEPS + 1);
    out.push(y);
    let add =
        |y: [f64; 3], k: [f64; 3], c: f64| [y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2]];
    for _ in 0..STEPS {
        let k1 = rhs(y);
        let k2 = rhs(add(y, k1, 0.5 * h));
        let k3 = rhs(add(y, k2, 0.5 * h));
        let k4 = rhs(add(y, k3, h));
        for c in 0..3 {
            y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
        }
        out.push(y);
    }
    out
}

impl Blasius {
    /// Shoots on f''(0) by the secant method until f'(eta_max) = 1 to round-off.
    pub fn solve() -> Self {
        let miss = |s: f64| integrate(s)[STEPS][1] - 1.0;
        let (mut a, mut b) = (0.3, 0.35);
        let (mut fa, mut fb) = (miss(a), miss(b));
        for _ in 0..50 {
            if fb.abs() < 1e-14 {
                break;
            }
            let c = b - fb * (b - a) / (fb - fa);
            (a, fa) = (b, fb);
            b = c;
            fb = miss(b);
        }
        Blasius {
            fpp0: b,
            d_eta: ETA_MAX / STEPS as f64,
            table: integrate(b),
        }
    }

    /// (f, f', f'') at `eta` (linear interpolation in the fine table; f' = 1 beyond it).
    pub fn at(&self, eta: f64) -> [f64; 3] {
        let x = (eta / self.d_eta).max(0.0);
        let i = (x as usize).min(STEPS - 1);
        if x >= STEPS as f64 {
            let last = self.table[STEPS];
            return [last[0] + (eta - ETA_MAX), 1.0, 0.0];
        }
        let f = x - i as f64;
        let (p, q) = (self.table[i], self.table[i + 1]);
        [0, 1, 2].map(|c| p[c] + f * (q[c] - p[c]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_shear_is_blasius() {
        let b = Blasius::solve();
        println!("f''(0) = {:.9}", b.fpp0);
        assert!((b.fpp0 - 0.332057).abs() < 1e-5, "{}", b.fpp0);
        // The displacement thickness: eta - f at the edge -> 1.7208.
        let edge = b.at(10.0);
        assert!((10.0 - edge[0] - 1.7208).abs() < 1e-3);
    }
}
