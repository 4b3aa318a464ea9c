//! Chapter 6: searching for gaits. The searches and the gaits themselves
//! are skills (`skills::search`, `skills::gaits`).
//!
//! * [`start_positions`] (6.2.2): the 392 interval cells and their postures.
//! * [`step_search`] (6.2.4): walking from every start position.
//! * [`weightings`] (figures 6.3-6.5): the weighting study.
//! * [`model_sweep`]: readings of the unprinted details, and the ablation.
//! * [`gait_discovery`] (6.3): the named gaits from the long walks.
//! * [`linearise`] (6.3.1): linearised gaits and how often they repeat.
//! * [`interleave`] (6.3.2, figure 6.15): gait execution interleaved with search.
//! * [`turning`] (figures 6.9-6.12): turning by searching toward another gait.
//! * [`linearise::return_map`]: linearise's `return-map` stage (the skill is
//!   `skills::return_map`).
//! * [`gait_switching`] (11.3.2): switching between gaits, directly and in chains.

pub mod gait_discovery;
pub mod gait_switching;
pub mod interleave;
pub mod linearise;
pub mod model_sweep;
pub mod start_positions;
pub mod step_search;
pub mod turning;
pub mod weightings;
