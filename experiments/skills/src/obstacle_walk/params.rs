//! What the walker sees and how it walks (`[virtual-evaluation.walk]`).

use serde::{Deserialize, Serialize};

model::params! {
    /// What the walker sees and how it walks (`[virtual-evaluation.walk]`).
    #[derive(Copy)]
    pub struct WalkParams {
        /// A difference of the ground ahead that counts as an obstacle, m.
        detect_m: f64 = 0.002, real(0.0, 0.1);
        /// How far ahead of the front foot the biped looks, m.
        look_ahead_m: f64 = 0.05, real(0.0, 1.0);
        /// Backtracks allowed in one walk (9.4: 5).
        max_backtracks: u64 = 5, count(0, 1000);
        /// Steps a walk may take before it counts as stuck.
        max_steps: u64 = 40, count(1, 10_000);
        /// Slices one step may take (under VEFs a step has no planned end).
        max_step_slices: u64 = 30, count(1, 1000);
        /// How many slices longer (or shorter) an adjusted step is at least.
        length_change: u64 = 2, count(1, 50);
        /// When the normal search finds no step, it searches again with its
        /// beam and its candidate step ends this many times wider (1: never).
        widen: u64 = 4, count(1, 100);
        /// What walks where no obstacle is in sight and no box holds the biped.
        normal: NormalWalk = NormalWalk::Controller;
        /// The controller takes a step only if it then holds the gait this
        /// many further executions on flat ground (predicted).
        hold_check: u64 = 3, count(0, 1000);
    }
}

/// What walks the normal steps (`walk.normal`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NormalWalk {
    /// gaitfarm's controller holding the walk's gait where it holds it,
    /// the search otherwise (a departure).
    #[default]
    Controller,
    /// The normal search alone.
    Search,
}

impl NormalWalk {
    pub fn name(self) -> &'static str {
        match self {
            NormalWalk::Controller => "controller",
            NormalWalk::Search => "search",
        }
    }
}

model::params! {
    /// `[terrain-walker]`: gaitfarm's terrain walker (a departure), walked
    /// beside the thesis's walker in 9.4 and chapter 10: how far it sees and
    /// how far it plans. It walks with no boxes: while the ground in view is
    /// not level it plans `plan-steps` steps ahead on the ground it sees.
    pub struct AheadParams {
        /// Its search (one of `[searches]`), with the obstacle's profile in
        /// its goal (`profile-lead-m`).
        search: String = "gaitfarm-capture".into();
        /// The free foot's height is measured above the highest ground from
        /// under it to this far ahead of it, m (the search's
        /// `profile-lead-m`).
        profile_lead_m: f64 = 0.02, real(0.0, 1.0);
        /// The ground ahead is read over the plane of the slope under the
        /// free foot (the search's `profile-over-slope`): on an even slope
        /// the foot's goal is the ground under it, where it lands, not the
        /// slope's rise `profile-lead-m` ahead, which no step end within
        /// the exchange window can meet. `false`: the highest ground ahead
        /// as it stands.
        profile_over_slope: bool = true;
        /// The ground is visible this far ahead of the front foot, m; beyond
        /// it the walker assumes the ground goes on as the last obstacle in
        /// view leaves it.
        sensing_range_m: f64 = 0.1, real(0.0, 1.0);
        /// Steps planned ahead while the ground in view is not level: every
        /// one must end where the next can start.
        plan_steps: u64 = 3, count(1, 20);
        /// Surviving step ends tried at each planned step, best first.
        plan_branches: u64 = 3, count(1, 50);
        /// Beam searches one plan may spend; when it is spent the plan that
        /// got furthest is taken.
        plan_budget: u64 = 30, count(1, 100_000);
    }
    check(p, c, searches: &std::collections::BTreeMap<String, crate::search::SearchParams>) {
        c.custom(
            "search",
            searches.contains_key(&p.search),
            &format!("`{}` is not one of the searches", p.search),
        );
    }
}

impl AheadParams {
    /// Whose numbers the terrain walker's departure rows are, in words.
    pub fn by(&self) -> String {
        format!(
            "gaitfarm's terrain walker (search `{}`, sensing range {} mm, {} steps planned)",
            self.search,
            (1000.0 * self.sensing_range_m).round(),
            self.plan_steps
        )
    }
}
