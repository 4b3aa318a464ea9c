//! The survival-time weights (5.5.3) that the searches' evaluation reads,
//! and the typical change of each dimension they are measured with (5.4).
//! Chapter 5's `survival-time` experiment measures both.

use serde::{Deserialize, Serialize};

use model::space;

/// The typical change of each dimension.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Ranges {
    /// Mean over random tests of (max - min) within the test.
    pub within_test: Vec<f64>,
    /// max - min over all random start states.
    pub across_starts: Vec<f64>,
}

impl Ranges {
    /// The range Δ is drawn from: the within-test range for what moves
    /// during a test (the robot's angles and rates, the distances to
    /// obstacles), and the spread across start states for the obstacles'
    /// sizes, which no test changes (within a test they only change when the
    /// nearest obstacle of a kind is passed).
    pub fn perturbation(&self, dim: usize) -> f64 {
        if space::is_obstacle_size(dim) {
            self.across_starts[dim]
        } else {
            self.within_test[dim]
        }
    }
}

/// Survival-time weights (5.5.3), per dimension of the 24-D space.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Weights {
    /// Mean |change of survival time| in slices, per dimension of the 24-D
    /// space (foot and hip height perturbed through φ and η).
    pub by_dim: Vec<f64>,
    /// The base parameters above the highest threshold: the inner state
    /// space (the thesis adds foot and hip height, which follow from the angles).
    pub inner: Vec<usize>,
}

impl Weights {
    /// The weights of θ ψ φ η ζ, foot height and hip height: chapter 6's
    /// evaluation.
    pub fn inner7(&self) -> [f64; 7] {
        let d = &self.by_dim;
        [
            d[0],
            d[1],
            d[2],
            d[3],
            d[4],
            d[space::FOOT_HEIGHT],
            d[space::HIP_HEIGHT],
        ]
    }
}
