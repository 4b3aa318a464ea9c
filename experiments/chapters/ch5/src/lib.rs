//! Chapter 5: structuring the state space.
//!
//! * [`operator_subspaces`] (5.3.1): which parameters each motor moves.
//! * [`lookup_table`] (5.3.2): look_up(parameter, ±) -> command.
//! * [`survival_time`] (5.4, 5.5.3): which parameters matter for survival,
//!   and how much: the weights of chapter 6's search.

pub mod lookup_table;
pub mod operator_subspaces;
pub mod survival_time;
