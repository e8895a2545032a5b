//! The sampled field as a message (topic `/field`, DESIGN.md recording contract), and its CSV
//! and MCAP files.

use super::{FrameKind, Sampling, Snapshot, grid_points};
use crate::record::mcap_sink::{Channel, McapFile};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The simulated velocity field on a rectilinear grid at one step (topic /field).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Field")]
pub struct Field {
    pub step: u64,
    pub t: f64,
    /// Frame of positions and velocities: lab, swimming or body; or piv (`field --like`):
    /// the PIV file's axes and units, x and z holding its x and y in m (y up), u and w in
    /// m/s as the PIV measures them, omega in 1/s.
    pub frame: String,
    /// How the model was sampled: solver (the solver's kernel at points), lamb-oseen (a
    /// display core of radius `core_radius`) or window (averaged over `window_x` x `window_z`).
    pub sampling: String,
    pub core_radius: f64,
    pub window_x: f64,
    pub window_z: f64,
    pub nx: u64,
    pub nz: u64,
    /// Grid axis in X (nx values, ascending).
    pub x: Vec<f64>,
    /// Grid axis in Z (nz values, ascending).
    pub z: Vec<f64>,
    /// X velocity at each node, row-major iz * nx + ix.
    pub u: Vec<f64>,
    /// Z velocity at each node.
    pub w: Vec<f64>,
    /// Counter-clockwise vorticity dw/dX - du/dZ at each node: the window's enclosed
    /// circulation over its area with a window, else second-order central differences of
    /// u, w (0 on the edges, where `valid` is 0).
    pub omega: Vec<f64>,
    /// 1 where the node is outside the body margin (and, for omega, not on the grid's edge
    /// without a window), else 0.
    pub valid: Vec<u8>,
}

impl Field {
    /// Samples `snap` on the grid `x` x `z` in `frame`; nodes within `body_margin` of the body
    /// are marked invalid and written as 0.
    pub fn sample(
        snap: &Snapshot,
        x: &[f64],
        z: &[f64],
        frame: FrameKind,
        sampling: Sampling,
        body_margin: f64,
    ) -> Field {
        let q = snap.velocity_on_grid(x, z, frame, sampling);
        let points = grid_points(x, z);
        let outside: Vec<bool> = snap
            .distance_to_body(&points, frame)
            .iter()
            .map(|&d| d > body_margin)
            .collect();
        let (omega, omega_ok) = match sampling {
            Sampling::Window { wx, wz } => (
                snap.window_vorticity(&points, frame, wx, wz),
                vec![true; points.len()],
            ),
            _ => central_vorticity(x, z, &q),
        };
        let (window_x, window_z, core_radius, name) = match sampling {
            Sampling::Window { wx, wz } => (wx, wz, 0.0, "window"),
            Sampling::LambOseen { radius } => (0.0, 0.0, radius, "lamb-oseen"),
            Sampling::Solver => (0.0, 0.0, snap.kernel.radius, "solver"),
        };
        let valid: Vec<bool> = outside
            .iter()
            .zip(&omega_ok)
            .map(|(a, b)| *a && *b)
            .collect();
        let keep = |v: f64, i: usize| if outside[i] { v } else { 0.0 };
        Field {
            step: snap.step,
            t: snap.t,
            frame: serde_plain(&frame),
            sampling: name.into(),
            core_radius,
            window_x,
            window_z,
            nx: x.len() as u64,
            nz: z.len() as u64,
            x: x.to_vec(),
            z: z.to_vec(),
            u: q.iter().enumerate().map(|(i, q)| keep(q.x, i)).collect(),
            w: q.iter().enumerate().map(|(i, q)| keep(q.y, i)).collect(),
            omega: omega
                .iter()
                .enumerate()
                .map(|(i, &w)| if valid[i] { w } else { 0.0 })
                .collect(),
            valid: valid.iter().map(|&v| u8::from(v)).collect(),
        }
    }

    /// One CSV row per node: x z u w omega valid (x y u v omega valid in PIV axes).
    pub fn write_csv(&self, out: &mut impl Write) -> std::io::Result<()> {
        if self.frame == "piv" {
            writeln!(out, "x,y,u,v,omega,valid")?;
        } else {
            writeln!(out, "x,z,u,w,omega,valid")?;
        }
        let nx = self.x.len();
        for (i, u) in self.u.iter().enumerate() {
            let (x, z) = (self.x[i % nx], self.z[i / nx]);
            writeln!(
                out,
                "{x},{z},{u},{},{},{}",
                self.w[i], self.omega[i], self.valid[i]
            )?;
        }
        Ok(())
    }

    /// Writes the field as the only message of a new MCAP file (topic /field).
    pub fn write_mcap(&self, path: &Path, recording: &str) -> anyhow::Result<()> {
        let schema = crate::record::topics::schema_text::<Field>();
        let channels = [Channel::json("/field", "undulate.Field", &schema)];
        let meta = [
            ("recording".to_string(), recording.to_string()),
            ("program".to_string(), "undulate field".to_string()),
        ];
        let mut file = McapFile::create(path, &channels, ("field", meta.into_iter().collect()))?;
        file.write(0, self.t, &serde_json::to_vec(self)?)?;
        file.finish()
    }
}

/// Second-order central-difference vorticity of a point-sampled grid field, the stencil the
/// PIV comparison applies to both fields (edges invalid).
fn central_vorticity(x: &[f64], z: &[f64], q: &[crate::Vec2]) -> (Vec<f64>, Vec<bool>) {
    use crate::piv::grid::{Grid, VectorField};
    let f = VectorField {
        grid: Grid {
            x: x.to_vec(),
            y: z.to_vec(),
        },
        u: q.iter().map(|q| q.x).collect(),
        v: q.iter().map(|q| q.y).collect(),
        valid: vec![true; q.len()],
    };
    let w = crate::piv::derivatives::vorticity(&f);
    (w.values, w.valid)
}

/// A unit enum's serde name ("lab", ...).
fn serde_plain<T: Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}
