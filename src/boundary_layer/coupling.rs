//! The viscous coupling (Sections 5.3.3, 5.6): the boundary layer on both sides of the body,
//! fed by a flow model's outer velocity, giving the skin friction that joins the body's loads.
//! It sees only arc lengths and velocities along the body, never which flow model runs.

use super::body::{BodyLayer, BoundaryLayerSection, Level, Sides};
use super::keller::NotConverged;
use crate::body::Friction;
use crate::flow::LayerStrip;
use crate::record::messages;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::rc::Rc;

/// The boundary layer's time level on each strip with the friction they exert together on the
/// segments, shared between trials (Jacobian columns reuse their base iterate's; the next
/// trial starts Newton from it).
pub type LayerLevel = Rc<(Vec<Level>, Friction)>;

/// The boundary layer of a run, from its start time on: one layer on each quasi-2D strip of
/// the flow model (one in 2D, one per strip of a lattice's half span).
#[derive(Serialize, Deserialize)]
pub struct ViscousCoupling {
    cfg: Option<BoundaryLayerSection>,
    /// A layer per strip once started (empty before).
    layers: Vec<BodyLayer>,
    start: Option<f64>,
    /// Station arc lengths on l (empty without a boundary layer).
    stations: Vec<f64>,
    speed: f64,
    length: f64,
    /// The span the loads are over (1 in 2D, 2 l_Y for the lattice), for the drag coefficient.
    span: f64,
    dt: f64,
}

/// What the trials of one step share: the last trial's level, Newton's start for the next.
#[derive(Default)]
pub struct StepGuess(RefCell<Option<LayerLevel>>);

impl ViscousCoupling {
    pub fn new(
        cfg: Option<BoundaryLayerSection>,
        start: Option<f64>,
        speed: f64,
        length: f64,
        span: f64,
        dt: f64,
    ) -> Self {
        ViscousCoupling {
            stations: cfg.as_ref().map_or_else(Vec::new, |c| c.grid().s),
            cfg,
            layers: Vec::new(),
            start,
            speed,
            length,
            span,
            dt,
        }
    }

    /// Sets the length of the steps to come (the layer's time levels are two apart, so any).
    pub fn set_step(&mut self, dt: f64) {
        self.dt = dt;
    }

    fn edge_at_stations(&self, sc: &[f64], side_velocity: &Sides<Vec<f64>>) -> Sides<Vec<f64>> {
        BodyLayer::edge_at_stations(&self.stations, self.length, self.speed, sc, side_velocity)
    }

    /// The layers' next level and their friction on segments with node arc lengths `nodes`
    /// and depths `depth`, for the strips' outer velocities at arc lengths `sc`: each strip's
    /// friction per unit span times its width, summed (issue 11); `frozen` (a base iterate's
    /// level) is reused as it is. None before the layer starts.
    #[allow(clippy::too_many_arguments)]
    pub fn trial(
        &self,
        sc: &[f64],
        strips: &[LayerStrip],
        t: f64,
        frozen: Option<&LayerLevel>,
        guess: &StepGuess,
        nodes: &[f64],
        depth: &[f64],
    ) -> Result<Option<LayerLevel>, NotConverged> {
        if self.layers.is_empty() {
            return Ok(None);
        }
        if let Some(f) = frozen {
            return Ok(Some(f.clone()));
        }
        let last = guess.0.borrow().clone();
        let mut levels = Vec::with_capacity(strips.len());
        let mut friction: Option<Friction> = None;
        for (j, (layer, strip)) in self.layers.iter().zip(strips).enumerate() {
            let edge = self.edge_at_stations(sc, &strip.side_velocity);
            let start = last.as_deref().map(|g| &g.0[j]);
            let level = layer.level(edge, self.dt, t, start)?;
            let f = layer.friction(&level, nodes, depth).times(strip.width);
            friction = Some(match friction {
                Some(sum) => sum.plus(&f),
                None => f,
            });
            levels.push(level);
        }
        let both = Rc::new((levels, friction.expect("a strip at least")));
        guess.0.replace(Some(both.clone()));
        Ok(Some(both))
    }

    /// Keeps the converged trial's levels, or starts the layers (quasi-steady Blasius on
    /// this step's outer velocity) once t reaches its start time.
    pub fn advance(
        &mut self,
        level: Option<&LayerLevel>,
        sc: &[f64],
        strips: &[LayerStrip],
        t: f64,
    ) {
        let Some(cfg) = &self.cfg else {
            return;
        };
        if !self.layers.is_empty() {
            if let Some(both) = level {
                for (layer, l) in self.layers.iter_mut().zip(&both.0) {
                    layer.accept(l.clone());
                }
            }
        } else if self.start.is_some_and(|t0| t >= t0 - 1e-9 * self.dt) {
            self.layers = strips
                .iter()
                .map(|strip| {
                    let edge = self.edge_at_stations(sc, &strip.side_velocity);
                    BodyLayer::start(cfg, self.speed, self.length, &edge)
                })
                .collect();
        }
    }

    /// The /drag message of a trial whose loads included the boundary layer: the first
    /// strip's distributions (the 2D layer, or the lattice's centre strip) and the whole
    /// body's drag, its coefficient on 0.5 rho U^2 l times the span.
    pub fn drag_record(
        &self,
        level: Option<&LayerLevel>,
        step: u64,
        t: f64,
    ) -> Option<messages::Drag> {
        let ((levels, friction), layer) = (level?.as_ref(), self.layers.first()?);
        let level = &levels[0];
        let [upper, lower] = layer.drag_per_length(level);
        let [backflow_upper, backflow_lower] = level.backflow();
        Some(messages::Drag {
            step,
            t,
            s: layer.stations(),
            upper,
            lower,
            e_upper: level.wall_shear[0].clone(),
            e_lower: level.wall_shear[1].clone(),
            edge_upper: level.edge[0].clone(),
            edge_lower: level.edge[1].clone(),
            total: friction.drag.iter().sum(),
            cd: friction.drag.iter().sum::<f64>()
                / (0.5 * self.speed.powi(2) * self.length * self.span),
            backflow: backflow_upper.iter().chain(&backflow_lower).any(|&b| b),
            backflow_upper,
            backflow_lower,
        })
    }
}
