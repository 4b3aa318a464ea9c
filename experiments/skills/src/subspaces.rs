//! Operator-specific subspaces R(u_j) (5.3.1): which parameters each motor
//! moves. The experiment that finds them is chapter 5's `operator-subspaces`.

use serde::{Deserialize, Serialize};

/// R(u1), R(u2), R(u3): dimension indices of the 24-D space.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Subspaces {
    pub motors: [Vec<usize>; 3],
}

impl Subspaces {
    pub fn contains(&self, motor: usize, dim: usize) -> bool {
        self.motors[motor].contains(&dim)
    }
}
