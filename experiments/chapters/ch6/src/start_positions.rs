//! 6.2.2: the 392 start positions.
//!
//! The ranges of θ, ψ, φ, ζ and η are split into 4 × 2 × 1 × 7 × 7 interval
//! cells; each cell gets a posture inside it with both feet on the ground
//! (the free foot within the exchange window of the surface), found by a
//! small search: a grid over θ, ψ, ζ, η inside the cell, φ solved from
//! foot height = 0 (clamped to its interval), the candidate nearest the
//! cell's centre among those that touch.

use serde::{Deserialize, Serialize};
use skills::starts::{StartPosition, StartPositions, StartPositionsParams, find_posture};

use model::Model;
use model::base::rng::UnitRng;
use stage::thesis;
use stage::{Artifacts, Experiment, StageKey, StageOutput, Table, TypedStage, erase};

/// What `start-positions` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub start_positions: skills::starts::StartPositionsParams,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: StartPositionsParams,
    model: model::ModelParams,
}

#[derive(Debug)]
pub struct Cells;

impl TypedStage for Cells {
    type Inputs = Inputs;
    type Context = Context;
    type Output = StartPosition;
    const KEY: StageKey = StageKey {
        experiment: "start-positions",
        stage: "cells",
    };

    fn prepare(m: &Inputs, _: &Artifacts) -> Context {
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
    use model::{BipedState, ModelParams, Terrain, Walker};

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
