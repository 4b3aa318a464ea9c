//! The biped's skills: what it can do, independent of the experiments that
//! measure it. Each skill takes the parameters it reads, never the whole
//! manifest, and never imports a chapter.
//!
//! * [`subspaces`] (5.3.1) and [`lookup`] (5.3.2): which parameters each
//!   motor moves, and look_up(parameter, ±) → command.
//! * [`weights`] (5.4, 5.5.3): the survival-time weights of the searches.
//! * [`starts`] (6.2.2): start cells and their postures.
//! * [`search`] (6.2.4): the thesis's greedy search and gaitfarm's beam
//!   search, their evaluation and goals; [`walks`]: walks as records.
//! * [`gaits`] (6.3, 6.3.1): gaits, their execution, linearisation, and
//!   the gait library; [`switching`] (11.3.2): switching between gaits.
//! * [`control`] (7.1, 7.2): the look-up-table controllers and controlled
//!   gait execution; [`walk`] (7.4): walking by the controlled gait alone.
//! * [`codes`] (8.1.2): torque codes 0-9 and the thesis's triplets;
//!   [`modify`] (8.1.1): the gait modifications; [`crossing`] (8.2): the
//!   hill-climbing search over modified gaits; [`lift`]: the search over
//!   gaits for foot height (the strong and weak pairs); [`exemplars`]:
//!   successful crossings and `exemplars.toml`.
//! * [`vef`] (9.1): virtual evaluation functions and 9.1.2's successor
//!   rule; [`obstacle_space`] (9.2): the boxes where each is used, and the
//!   boundary adjuster as rounds of candidates to score.
//! * [`return_map`]: a gait's one-execution map, its spectrum, the
//!   torque-free support leg and the gait's fixed point (gaitfarm's
//!   analysis of 6.3.1); [`step_feedback`]: gaitfarm's step-to-step
//!   controller built on it (a departure from chapter 7), and
//!   [`estimator`]: its Kalman filter on the slices, for noisy senses.

pub mod codes;
pub mod control;
pub mod crossing;
pub mod estimator;
pub mod exemplars;
pub mod gaits;
pub mod lift;
pub mod lookup;
pub mod modify;
pub mod obstacle_space;
pub mod obstacle_walk;
pub mod return_map;
pub mod search;
pub mod starts;
pub mod step_feedback;
pub mod subspaces;
pub mod switching;
pub mod vef;
pub mod walk;
pub mod walks;
pub mod weights;
