//! 6.2.2: the 392 start positions.
//!
//! The ranges of θ, ψ, φ, ζ and η are split into 4 × 2 × 1 × 7 × 7 interval
//! cells; each cell gets a posture inside it with both feet on the ground
//! (the free foot within the exchange window of the surface), found by a
//! small search: a grid over θ, ψ, ζ, η inside the cell, φ solved from
//! foot height = 0 (clamped to its interval), the candidate nearest the
//! cell's centre among those that touch.

use serde::{Deserialize, Serialize};

use crate::manifest::Checker;
use crate::model::{BipedState, Model, Terrain, Walker};
use crate::pipeline::{Artifacts, Experiment, StageKey, StageOutput, Table, TypedStage, erase};
use crate::rng::UnitRng;
use crate::{Manifest, thesis};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct StartPositionsParams {
    /// Interval boundaries per angle, in the order θ ψ φ η ζ (rad); each
    /// entry is one cell `[lo, hi]`.
    pub theta: Vec<[f64; 2]>,
    pub psi: Vec<[f64; 2]>,
    pub phi: Vec<[f64; 2]>,
    pub eta: Vec<[f64; 2]>,
    pub zeta: Vec<[f64; 2]>,
    /// Grid points per angle inside a cell for the posture search.
    pub grid: u64,
}

fn pitch_cells() -> Vec<[f64; 2]> {
    vec![
        [-0.2, -0.1],
        [-0.1, -0.05],
        [-0.05, -0.01],
        [-0.01, 0.01],
        [0.01, 0.05],
        [0.05, 0.1],
        [0.1, 0.2],
    ]
}

impl Default for StartPositionsParams {
    fn default() -> Self {
        StartPositionsParams {
            theta: vec![[-0.15, -0.08], [-0.08, 0.0], [0.0, 0.08], [0.08, 0.15]],
            psi: vec![[-0.2, -0.05], [0.05, 0.2]],
            phi: vec![[-0.2, 0.0]],
            eta: pitch_cells(),
            zeta: pitch_cells(),
            grid: 5,
        }
    }
}

impl StartPositionsParams {
    pub(crate) fn check(&self, c: &mut Checker) {
        for (name, cells) in self.axes() {
            c.custom(
                name,
                !cells.is_empty() && cells.len() <= 100,
                "1 to 100 intervals",
            );
            for (i, cell) in cells.iter().enumerate() {
                c.interval(&format!("{name}[{i}]"), *cell, -1.5, 1.5);
            }
        }
        c.count("grid", self.grid, 1, 50);
    }

    fn axes(&self) -> [(&'static str, &Vec<[f64; 2]>); 5] {
        [
            ("theta", &self.theta),
            ("psi", &self.psi),
            ("phi", &self.phi),
            ("eta", &self.eta),
            ("zeta", &self.zeta),
        ]
    }

    /// Number of cells (392 by default).
    pub fn cells(&self) -> u64 {
        self.axes().iter().map(|(_, c)| c.len() as u64).product()
    }

    /// The intervals of cell `i`, in the order θ ψ φ η ζ; θ varies slowest.
    pub fn cell(&self, mut i: u64) -> [[f64; 2]; 5] {
        let axes = self.axes();
        let mut out = [[0.0; 2]; 5];
        for k in (0..5).rev() {
            let n = axes[k].1.len() as u64;
            out[k] = axes[k].1[(i % n) as usize];
            i /= n;
        }
        out
    }
}

/// A start cell and the posture found for it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartPosition {
    pub cell: u64,
    pub intervals: [[f64; 2]; 5],
    /// The posture (at rest), or `None` when no posture of the cell has
    /// both feet on the ground.
    pub posture: Option<[f64; 5]>,
    /// Free-foot height of the best posture tried, m.
    pub foot_height_m: f64,
}

/// The start positions, an artifact for chapter 6's searches.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StartPositions {
    pub cells: Vec<StartPosition>,
}

impl StartPositions {
    /// The cells that have a posture.
    pub fn feasible(&self) -> impl Iterator<Item = (u64, [f64; 5])> + '_ {
        self.cells
            .iter()
            .filter_map(|c| c.posture.map(|p| (c.cell, p)))
    }
}

fn grid(cell: [f64; 2], n: u64) -> Vec<f64> {
    if n == 1 {
        return vec![0.5 * (cell[0] + cell[1])];
    }
    (0..n)
        .map(|i| {
            (cell[0] + (cell[1] - cell[0]) * i as f64 / (n - 1) as f64).clamp(cell[0], cell[1])
        })
        .collect()
}

/// Searches cell `intervals` for a posture with both feet on the ground.
pub fn find_posture(
    model: &Model,
    intervals: &[[f64; 2]; 5],
    grid_points: u64,
) -> (Option<[f64; 5]>, f64) {
    let p = model.params();
    let (l, r2) = (p.leg_length_m, 2.0 * p.hip_half_width_m);
    let centre: [f64; 5] = std::array::from_fn(|k| 0.5 * (intervals[k][0] + intervals[k][1]));
    let width: [f64; 5] = std::array::from_fn(|k| (intervals[k][1] - intervals[k][0]).max(1e-9));
    let flat = Terrain::flat();
    let mut best: Option<(f64, [f64; 5], f64)> = None; // (cost, posture, |fh|)
    let mut closest_fh = f64::INFINITY;
    let [gt, gp, ge, gz] = [0, 1, 3, 4].map(|k| grid(intervals[k], grid_points));
    for &theta in &gt {
        for &psi in &gp {
            for &eta in &ge {
                for &zeta in &gz {
                    // fh = L (cosθ cosη - cosφ cosζ) + 2r sinψ = 0, φ ≤ 0 within its cell.
                    let c = (l * theta.cos() * eta.cos() + r2 * psi.sin()) / (l * zeta.cos());
                    let solved = if c.abs() <= 1.0 { -c.acos() } else { 0.0 };
                    let phi = solved.clamp(intervals[2][0], intervals[2][1]);
                    let q = [theta, psi, phi, eta, zeta];
                    let w = Walker::at_origin(BipedState::at_rest(q));
                    let fh = w.clearance(model, &flat);
                    closest_fh = closest_fh.min(fh.abs());
                    if fh.abs() > p.contact.exchange_window_m
                        || w.posture_failure(model, &flat).is_some()
                    {
                        continue;
                    }
                    let dist: f64 = (0..5)
                        .map(|k| ((q[k] - centre[k]) / width[k]).powi(2))
                        .sum();
                    // Exact contact first, then nearness to the centre.
                    let cost = dist + fh.abs() / p.contact.exchange_window_m.max(1e-9);
                    if best.is_none_or(|(b, _, _)| cost < b) {
                        best = Some((cost, q, fh.abs()));
                    }
                }
            }
        }
    }
    match best {
        Some((_, q, fh)) => (Some(q), fh),
        None => (None, closest_fh),
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: StartPositionsParams,
    model: crate::model::ModelParams,
}

#[derive(Debug)]
pub struct Cells;

impl TypedStage for Cells {
    type Context = Context;
    type Output = StartPosition;
    const KEY: StageKey = StageKey {
        experiment: "start-positions",
        stage: "cells",
    };

    fn prepare(m: &Manifest, _: &Artifacts) -> Context {
        Context {
            params: m.start_positions.clone(),
            model: m.model,
        }
    }
    fn units(c: &Context) -> u64 {
        c.params.cells()
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> StartPosition {
        let model = Model::new(c.model);
        let intervals = c.params.cell(unit);
        let (posture, fh) = find_posture(&model, &intervals, c.params.grid);
        StartPosition {
            cell: unit,
            intervals,
            posture,
            foot_height_m: fh,
        }
    }
    fn gather(
        _: &Context,
        cells: Vec<StartPosition>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let mut t = Table::new(
            "start-positions",
            &[
                "cell",
                "theta_lo",
                "theta_hi",
                "psi_lo",
                "psi_hi",
                "phi_lo",
                "phi_hi",
                "eta_lo",
                "eta_hi",
                "zeta_lo",
                "zeta_hi",
                "feasible",
                "theta",
                "psi",
                "phi",
                "eta",
                "zeta",
                "foot_height_mm",
                "reason",
            ],
        );
        for c in &cells {
            let mut row = vec![c.cell.into()];
            for iv in &c.intervals {
                row.push(iv[0].into());
                row.push(iv[1].into());
            }
            row.push(i64::from(c.posture.is_some()).into());
            match c.posture {
                Some(q) => row.extend(q.iter().map(|&v| v.into())),
                None => row.extend((0..5).map(|_| "".into())),
            }
            row.push((c.foot_height_m * 1000.0).into());
            row.push(
                if c.posture.is_some() {
                    ""
                } else {
                    "no posture of the cell has both feet on the ground"
                }
                .into(),
            );
            t.push(row);
        }
        out.tables.push(t);
        let n = cells.iter().filter(|c| c.posture.is_some()).count();
        out.metrics
            .push(thesis::metric("start-positions", "count", n as f64));
        out.notes.push(format!(
            "{n} of {} cells have a posture with the free foot within the exchange window of the ground.",
            cells.len()
        ));
        artifacts.start_positions = Some(StartPositions { cells });
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "start-positions",
    section: "6.2.2",
    requires: &[],
    stages: &[erase::<Cells>()],
    method: "The thesis's 392 interval cells (θ 4, ψ 2, φ 1, ζ 7, η 7). In each cell a grid of 5 \
             values per angle for θ, ψ, ζ and η is searched, φ solved from free-foot height 0 and \
             clamped to its interval; among the postures whose free foot is within the exchange \
             window (5 mm) of the ground, the one nearest the cell's centre is kept. \"Both feet \
             touch the ground\" is read as that window, the same tolerance the support exchange uses.",
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelParams;

    #[test]
    fn every_start_posture_has_both_feet_on_the_ground_inside_its_cell() {
        let model = Model::new(ModelParams::default());
        let params = StartPositionsParams::default();
        assert_eq!(params.cells(), 392);
        let mut feasible = 0;
        for i in (0..392).step_by(7) {
            let iv = params.cell(i);
            let (posture, _) = find_posture(&model, &iv, params.grid);
            if let Some(q) = posture {
                feasible += 1;
                let w = Walker::at_origin(BipedState::at_rest(q));
                assert!(w.can_exchange(&model, &Terrain::flat()).is_ok(), "cell {i}");
                assert!(w.clearance(&model, &Terrain::flat()).abs() <= 0.005 + 1e-12);
                for k in 0..5 {
                    assert!(q[k] >= iv[k][0] && q[k] <= iv[k][1], "cell {i} angle {k}");
                }
            }
        }
        // Not vacuous: the model of record's 5 mm window admits every cell.
        assert_eq!(feasible, 56);
    }
}
