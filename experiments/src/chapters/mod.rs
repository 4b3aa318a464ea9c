//! The experiments, grouped by the thesis chapter they reproduce. Each
//! chapter's stages measure the biped's skills (`crate::skills`) and hand
//! on artifacts (`crate::stage::Artifacts`); a chapter never imports
//! another chapter.

pub mod ch5;
pub mod ch6;
pub mod ch7;
pub mod ch8;
pub mod ch9;
