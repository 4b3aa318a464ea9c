//! Chapter 8: interpreting and modifying gaits as qualitative functions.
//! The torque codes, the modifications, the crossing search, the search
//! for lifting gaits and the exemplars are skills (`skills::codes`,
//! `modify`, `crossing`, `lift`, `exemplars`).
//!
//! * [`qualitative`] (8.1-8.3): lifting pairs, then fences of 2-20 mm
//!   (strong and weak, with and without training, closer, further,
//!   transfer) and every other obstacle kind; figures 8.1-8.17.

pub mod qualitative;
