//! Start postures (6.2.2): the interval cells of θ, ψ, φ, ζ and η, and the
//! small search that finds each cell a posture with both feet on the
//! ground: a grid over θ, ψ, ζ, η inside the cell, φ solved from foot
//! height = 0 (clamped to its interval), the candidate nearest the cell's
//! centre among those that touch. Chapter 6's `start-positions` experiment
//! runs it over every cell.

use serde::{Deserialize, Serialize};

use model::{BipedState, Model, Terrain, Walker};

model::params! {
    /// `[start-positions]` (6.2.2): the interval cells of the start angles.
    pub struct StartPositionsParams {
        /// Interval boundaries per angle, in the order θ ψ φ η ζ (rad); each
        /// entry is one cell `[lo, hi]`.
        theta: Vec<[f64; 2]> = vec![[-0.15, -0.08], [-0.08, 0.0], [0.0, 0.08], [0.08, 0.15]];
        psi: Vec<[f64; 2]> = vec![[-0.2, -0.05], [0.05, 0.2]];
        phi: Vec<[f64; 2]> = vec![[-0.2, 0.0]];
        eta: Vec<[f64; 2]> = pitch_cells();
        zeta: Vec<[f64; 2]> = pitch_cells();
        /// Grid points per angle inside a cell for the posture search.
        grid: u64 = 5, count(1, 50);
    }
    check(p, c) {
        for (name, cells) in p.axes() {
            c.custom(
                name,
                !cells.is_empty() && cells.len() <= 100,
                "1 to 100 intervals",
            );
            for (i, cell) in cells.iter().enumerate() {
                c.interval(&format!("{name}[{i}]"), *cell, -1.5, 1.5);
            }
        }
    }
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

impl StartPositionsParams {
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
