//! What `piv compare` writes (spec piv.md 6, 3.7): metrics.json (with its schema in
//! `schemas/`), metrics.csv, fields.csv, vortices.csv, compare.svg and compare.png, and
//! compare.mcap with the topics /field, /piv and /piv_compare.

use super::compare::{Comparison, Settings, Vortex};
use super::map::Mapping;
use super::median::MedianReport;
use super::metrics::Metrics;
use super::plot::{Figure, Marker, Panel};
use crate::field::output::Field;
use crate::plot::ColorScale;
use crate::record::mcap_sink::{Channel, McapFile};
use crate::record::topics::schema_text;
use anyhow::Context;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// metrics.json: inputs, mapping, matched step, every metric, the vortices and the wake.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[schemars(title = "undulate.PivMetrics")]
pub struct MetricsFile<'a> {
    pub recording: String,
    #[serde(flatten)]
    pub comparison: &'a Comparison,
    /// What the names mean.
    pub definitions: Vec<(String, String)>,
}

/// metrics.json of `piv compare --phase-bins` (spec 3.5): the frames' phases and one row per
/// bin that holds frames (its full comparison in the bin's directory).
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[schemars(title = "undulate.PivPhaseBins")]
pub struct PhaseBinsFile {
    pub recording: String,
    pub files: Vec<String>,
    /// Each frame's PIV time (s) and tail-beat phase (degrees, 0 at the tail's up-crossing).
    pub frame_time: Vec<f64>,
    pub frame_phase_deg: Vec<f64>,
    /// The experiment's phase zeros (s).
    pub phase_zeros: Vec<f64>,
    /// Number of equal phase bins, starting at 0 degrees.
    pub bins: usize,
    /// A node of a bin is valid with at least this many valid frames.
    pub n_min: usize,
    /// The model is averaged at the frames' phases over its last this many complete cycles.
    pub model_cycles: usize,
    pub mapping: Mapping,
    pub settings: Settings,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_test: Option<MedianReport>,
    pub rows: Vec<BinRow>,
}

/// One phase bin of [`PhaseBinsFile`].
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct BinRow {
    pub bin: usize,
    pub phase_lo_deg: f64,
    pub phase_hi_deg: f64,
    /// Indices of the frames (files) in the bin.
    pub frames: Vec<usize>,
    /// The model's steps averaged into the bin.
    pub model_steps: Vec<u64>,
    /// Nodes with at least n_min valid frames.
    pub nodes_valid: usize,
    /// rms(std) / rms(mean) of the measured velocity over the valid nodes (0 if undefined).
    pub variability: f64,
    pub variability_defined: bool,
    pub metrics: Metrics,
    pub omega_nrmse: f64,
    pub vortices_measured: usize,
    pub vortices_simulated: usize,
    pub matched: usize,
    /// The directory with the bin's full comparison.
    pub dir: String,
}

/// Writes the phase bins' metrics.json and metrics.csv (one row per bin) into `dir`.
pub fn write_bins(file: &PhaseBinsFile, dir: &Path) -> anyhow::Result<()> {
    let put = |name: &str, bytes: Vec<u8>| -> anyhow::Result<()> {
        let path = dir.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))
    };
    put("metrics.json", serde_json::to_vec_pretty(file)?)?;
    let mut csv = String::from(
        "bin,phase_lo_deg,phase_hi_deg,frames,model_steps,nodes_valid,variability,n,rms,nrmse,ri,msi,wri,wmi,r_u,r_v,r_omega,omega_nrmse,vortices_piv,vortices_sim,matched\n",
    );
    for r in &file.rows {
        let m = &r.metrics;
        csv += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.bin,
            r.phase_lo_deg,
            r.phase_hi_deg,
            r.frames.len(),
            r.model_steps.len(),
            r.nodes_valid,
            r.variability,
            m.n,
            m.rms,
            m.nrmse,
            m.ri,
            m.msi,
            m.wri,
            m.wmi,
            m.r_u,
            m.r_v,
            m.r_omega,
            r.omega_nrmse,
            r.vortices_measured,
            r.vortices_simulated,
            r.matched
        );
    }
    put("metrics.csv", csv.into_bytes())
}

/// The mapped measurement on the /field layout (topic /piv).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.Piv")]
pub struct Piv {
    pub step: u64,
    pub t: f64,
    /// The files averaged into it, comma-separated.
    pub file: String,
    pub nx: u64,
    pub nz: u64,
    /// Comparison-frame axes (PIV axes, l units from the reference point).
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    /// Measured velocity in units of U, PIV axes, lab frame unless the comparison says
    /// otherwise; row-major iz * nx + ix; 0 where not valid.
    pub u: Vec<f64>,
    pub w: Vec<f64>,
    pub omega: Vec<f64>,
    /// 1 where the node is compared (valid PIV vector, outside the body margin, in the ROI).
    pub valid: Vec<u8>,
}

/// The comparison's scalars and vortices at one step (topic /piv_compare).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "undulate.PivCompare")]
pub struct PivCompare {
    pub step: u64,
    pub t: f64,
    pub n: u64,
    pub rms: f64,
    pub nrmse: f64,
    pub ri: f64,
    pub msi: f64,
    pub wri: f64,
    pub wmi: f64,
    pub r_u: f64,
    pub r_w: f64,
    pub omega_nrmse: f64,
    pub omega_r: f64,
    /// Measured vortices: simulation coordinates and circulation (clockwise positive).
    pub piv_vx: Vec<f64>,
    pub piv_vz: Vec<f64>,
    pub piv_gamma: Vec<f64>,
    pub sim_vx: Vec<f64>,
    pub sim_vz: Vec<f64>,
    pub sim_gamma: Vec<f64>,
    /// Matched pairs: index into the measured and the simulated vortices.
    pub match_piv: Vec<u64>,
    pub match_sim: Vec<u64>,
    pub spacing_a: f64,
    pub spacing_b: f64,
    pub jet_angle_deg: f64,
    /// Names of the metrics above that are defined (undefined ones are written as 0).
    pub defined: Vec<String>,
}

/// The schema files of the comparison outputs.
pub fn schemas() -> Vec<(&'static str, String)> {
    vec![
        ("piv.json", schema_text::<Piv>()),
        ("piv_compare.json", schema_text::<PivCompare>()),
        ("piv_metrics.json", schema_text::<MetricsFile<'static>>()),
        ("piv_phase_bins.json", schema_text::<PhaseBinsFile>()),
    ]
}

const DEFINITIONS: [(&str, &str); 9] = [
    (
        "frame",
        "comparison frame: PIV axes, lengths in body lengths l from the reference point, velocities in U",
    ),
    ("rms", "sqrt(mean |q_s - q_e|^2) over compared nodes"),
    ("nrmse", "rms / sqrt(mean |q_e|^2)"),
    ("ri", "relevance index sum q_e.q_s / (|Q_e| |Q_s|)"),
    (
        "msi",
        "magnitude similarity 1 - ||Q_e| - |Q_s|| / max(|Q_e|, |Q_s|)",
    ),
    (
        "wri",
        "weighted local similarity sum w LSI / sum w, w = |q_e|",
    ),
    (
        "wmi",
        "weighted local magnitude index sum w LMI / sum w, w = |q_e|",
    ),
    (
        "omega",
        "counter-clockwise vorticity, second-order central differences on both fields",
    ),
    (
        "vortices",
        "Gamma1 local maxima grown into Gamma2 > 2/pi regions (Graftieaux et al. 2001); gamma clockwise positive",
    ),
];

/// Writes every output of `c` into `dir`; returns the paths written.
pub fn write_all(c: &Comparison, recording: &Path, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    let mut put = |name: &str, bytes: Vec<u8>| -> anyhow::Result<()> {
        let path = dir.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
        Ok(())
    };
    let file = metrics_file(c, recording);
    put("metrics.json", serde_json::to_vec_pretty(&file)?)?;
    put("metrics.csv", metrics_csv(c))?;
    put("fields.csv", fields_csv(c)?)?;
    put("vortices.csv", vortices_csv(c)?)?;
    let figure_data = FigureData::of(c);
    let fig = figure_data.figure(c);
    for (name, png) in [("compare.svg", false), ("compare.png", true)] {
        let path = dir.join(name);
        if png {
            crate::plot::write_png(&fig, &path)?;
        } else {
            crate::plot::write_svg(&fig, &path)?;
        }
        written.push(path);
    }
    let path = dir.join("compare.mcap");
    write_mcap(c, recording, &path)?;
    written.push(path);
    Ok(written)
}

fn metrics_file<'a>(c: &'a Comparison, recording: &Path) -> MetricsFile<'a> {
    MetricsFile {
        recording: recording.display().to_string(),
        comparison: c,
        definitions: DEFINITIONS
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect(),
    }
}

fn metrics_csv(c: &Comparison) -> Vec<u8> {
    let m = &c.metrics;
    let head = "step,t,n,rms,nrmse,ri,msi,wri,wmi,r_u,r_v,r_omega,omega_nrmse,vortices_piv,vortices_sim,matched";
    let row = format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        c.step,
        c.t,
        m.n,
        m.rms,
        m.nrmse,
        m.ri,
        m.msi,
        m.wri,
        m.wmi,
        m.r_u,
        m.r_v,
        m.r_omega,
        c.omega_nrmse,
        c.vortices_measured.len(),
        c.vortices_simulated.len(),
        c.matching.pairs.len()
    );
    format!("{head}\n{row}\n").into_bytes()
}

fn fields_csv(c: &Comparison) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    writeln!(
        out,
        "xi,eta,x,z,u_piv,w_piv,u_sim,w_sim,omega_piv,omega_sim,valid"
    )?;
    let (e, s) = (&c.measured, &c.simulated);
    let x_ref = crate::Vec2::new(c.x_ref.x, c.x_ref.z);
    for k in 0..e.u.len() {
        let (ix, iy) = e.grid.node(k);
        let (xi, eta) = (e.grid.x[ix], e.grid.y[iy]);
        let p = c.mapping.frame_to_sim(crate::Vec2::new(xi, eta), x_ref);
        let ok = |f: bool, v: f64| if f { v + 0.0 } else { 0.0 };
        writeln!(
            out,
            "{xi},{eta},{},{},{},{},{},{},{},{},{}",
            p.x,
            p.y,
            ok(e.valid[k], e.u[k]),
            ok(e.valid[k], e.v[k]),
            ok(s.valid[k], s.u[k]),
            ok(s.valid[k], s.v[k]),
            ok(c.omega_measured.valid[k], c.omega_measured.values[k]),
            ok(c.omega_simulated.valid[k], c.omega_simulated.values[k]),
            u8::from(e.valid[k] && s.valid[k])
        )?;
    }
    Ok(out)
}

fn vortices_csv(c: &Comparison) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    writeln!(
        out,
        "source,index,xi,eta,x,z,gamma,core_radius,peak_omega,gamma1_peak,matched_with"
    )?;
    for (source, list) in [
        ("piv", &c.vortices_measured),
        ("sim", &c.vortices_simulated),
    ] {
        for (i, v) in list.iter().enumerate() {
            let partner = c.matching.pairs.iter().find_map(|p| match source {
                "piv" => (p.measured == i).then_some(p.simulated),
                _ => (p.simulated == i).then_some(p.measured),
            });
            let partner = partner.map_or_else(|| "-1".to_string(), |p| p.to_string());
            writeln!(
                out,
                "{source},{i},{},{},{},{},{},{},{},{},{partner}",
                v.xi, v.eta, v.x, v.z, v.gamma, v.core_radius, v.peak_omega, v.gamma1_peak
            )?;
        }
    }
    Ok(out)
}

/// Figure inputs in PIV coordinates (m) with values masked.
struct FigureData {
    x: Vec<f64>,
    y: Vec<f64>,
    speed_diff: Vec<f64>,
    diff_valid: Vec<bool>,
    body: Vec<(f64, f64)>,
    caption: String,
}

impl FigureData {
    fn of(c: &Comparison) -> Self {
        let scale = c.mapping.length / c.l;
        let (ax, ay) = (c.mapping.at[0], c.mapping.at[1]);
        let (e, s) = (&c.measured, &c.simulated);
        let diff_valid: Vec<bool> = e
            .valid
            .iter()
            .zip(&s.valid)
            .map(|(a, b)| *a && *b)
            .collect();
        FigureData {
            x: e.grid.x.iter().map(|xi| ax + scale * xi).collect(),
            y: e.grid.y.iter().map(|eta| ay + scale * eta).collect(),
            speed_diff: (0..e.u.len())
                .map(|k| (s.u[k] - e.u[k]).hypot(s.v[k] - e.v[k]))
                .collect(),
            diff_valid,
            body: c
                .body
                .iter()
                .map(|(a, b)| (ax + scale * a, ay + scale * b))
                .collect(),
            caption: caption(c),
        }
    }

    fn figure<'a>(&'a self, c: &'a Comparison) -> Figure<'a> {
        let scale = c.mapping.length / c.l;
        let markers = |v: &[Vortex]| -> Vec<Marker> {
            v.iter()
                .map(|v| Marker {
                    x: c.mapping.at[0] + scale * v.xi,
                    y: c.mapping.at[1] + scale * v.eta,
                    gamma: v.gamma,
                })
                .collect()
        };
        Figure {
            x: &self.x,
            y: &self.y,
            panels: vec![
                Panel {
                    title: "PIV",
                    u: &c.measured.u,
                    v: &c.measured.v,
                    scalar: &c.omega_measured.values,
                    scalar_label: "ω (U/l)",
                    scale: ColorScale::Diverging,
                    valid: &c.omega_measured.valid,
                    arrows: true,
                },
                Panel {
                    title: "Model (window-averaged)",
                    u: &c.simulated.u,
                    v: &c.simulated.v,
                    scalar: &c.omega_simulated.values,
                    scalar_label: "ω (U/l)",
                    scale: ColorScale::Diverging,
                    valid: &c.omega_simulated.valid,
                    arrows: true,
                },
                Panel {
                    title: "|Δq| model − PIV",
                    u: &c.measured.u,
                    v: &c.measured.v,
                    scalar: &self.speed_diff,
                    scalar_label: "|Δq| (U)",
                    scale: ColorScale::Sequential,
                    valid: &self.diff_valid,
                    arrows: false,
                },
            ],
            body: &self.body,
            markers: vec![
                markers(&c.vortices_measured),
                markers(&c.vortices_simulated),
                Vec::new(),
            ],
            x_label: "x (m, PIV)",
            y_label: "y (m, PIV)",
            caption: &self.caption,
        }
    }
}

/// The line under the figure (and `piv compare`'s summary): step, time and the headline
/// metrics.
pub fn caption(c: &Comparison) -> String {
    let m = &c.metrics;
    format!(
        "step {} (t = {:.4}), {} nodes: RI = {:.3}, NRMSE = {:.3}, MSI = {:.3}; vortices PIV {} / model {} / matched {}",
        c.step,
        c.t,
        m.n,
        m.ri,
        m.nrmse,
        m.msi,
        c.vortices_measured.len(),
        c.vortices_simulated.len(),
        c.matching.pairs.len()
    )
}

fn write_mcap(c: &Comparison, recording: &Path, path: &Path) -> anyhow::Result<()> {
    let (field_schema, piv_schema, cmp_schema) = (
        schema_text::<Field>(),
        schema_text::<Piv>(),
        schema_text::<PivCompare>(),
    );
    let channels = [
        Channel::json("/field", "undulate.Field", &field_schema),
        Channel::json("/piv", "undulate.Piv", &piv_schema),
        Channel::json("/piv_compare", "undulate.PivCompare", &cmp_schema),
    ];
    let meta = [
        ("recording".to_string(), recording.display().to_string()),
        ("files".to_string(), c.files.join(",")),
    ];
    let mut file = McapFile::create(path, &channels, ("piv_compare", meta.into_iter().collect()))?;
    let (e, s) = (&c.measured, &c.simulated);
    let zero = |ok: &[bool], v: &[f64]| -> Vec<f64> {
        v.iter()
            .zip(ok)
            .map(|(v, ok)| if *ok { *v + 0.0 } else { 0.0 })
            .collect()
    };
    let field = Field {
        step: c.step,
        t: c.t,
        frame: "comparison".into(),
        sampling: "window".into(),
        core_radius: 0.0,
        window_x: c.window[0],
        window_z: c.window[1],
        nx: s.grid.nx() as u64,
        nz: s.grid.ny() as u64,
        x: s.grid.x.clone(),
        z: s.grid.y.clone(),
        u: zero(&s.valid, &s.u),
        w: zero(&s.valid, &s.v),
        omega: zero(&c.omega_simulated.valid, &c.omega_simulated.values),
        valid: s.valid.iter().map(|&v| u8::from(v)).collect(),
    };
    let piv = Piv {
        step: c.step,
        t: c.t,
        file: c.files.join(","),
        nx: e.grid.nx() as u64,
        nz: e.grid.ny() as u64,
        x: e.grid.x.clone(),
        z: e.grid.y.clone(),
        u: zero(&e.valid, &e.u),
        w: zero(&e.valid, &e.v),
        omega: zero(&c.omega_measured.valid, &c.omega_measured.values),
        valid: e.valid.iter().map(|&v| u8::from(v)).collect(),
    };
    let m = &c.metrics;
    let pick = |v: &[Vortex], f: fn(&Vortex) -> f64| -> Vec<f64> { v.iter().map(f).collect() };
    let mut defined: Vec<String> = m.defined.iter().map(|s| s.to_string()).collect();
    defined.extend(c.wake_defined.iter().map(|s| s.to_string()));
    let cmp = PivCompare {
        step: c.step,
        t: c.t,
        n: m.n as u64,
        rms: m.rms,
        nrmse: m.nrmse,
        ri: m.ri,
        msi: m.msi,
        wri: m.wri,
        wmi: m.wmi,
        r_u: m.r_u,
        r_w: m.r_v,
        omega_nrmse: c.omega_nrmse,
        omega_r: m.r_omega,
        piv_vx: pick(&c.vortices_measured, |v| v.x),
        piv_vz: pick(&c.vortices_measured, |v| v.z),
        piv_gamma: pick(&c.vortices_measured, |v| v.gamma),
        sim_vx: pick(&c.vortices_simulated, |v| v.x),
        sim_vz: pick(&c.vortices_simulated, |v| v.z),
        sim_gamma: pick(&c.vortices_simulated, |v| v.gamma),
        match_piv: c.matching.pairs.iter().map(|p| p.measured as u64).collect(),
        match_sim: c
            .matching
            .pairs
            .iter()
            .map(|p| p.simulated as u64)
            .collect(),
        spacing_a: c.spacing_a,
        spacing_b: c.spacing_b,
        jet_angle_deg: c.jet_angle_deg,
        defined,
    };
    file.write(0, c.t, &serde_json::to_vec(&field)?)?;
    file.write(1, c.t, &serde_json::to_vec(&piv)?)?;
    file.write(2, c.t, &serde_json::to_vec(&cmp)?)?;
    file.finish()
}
