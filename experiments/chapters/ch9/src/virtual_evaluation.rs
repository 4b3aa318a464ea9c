//! Chapter 9's experiment: from chapter 8's crossings to a generic
//! ability to cross obstacles.
//!
//! 1. `annotate` (9.1, 9.2.1, 9.2.2): one unit per exemplar. Every state
//!    of the crossing where the biped sees the obstacle gets its standard
//!    successor; the gather labels each with its virtual evaluation
//!    function (VEF) at the threshold θ and spans one box per non-zero VEF.
//!    The unit also re-executes the exemplar with each outer parameter of
//!    its obstacle changed, to find the obstacle space's dimensions.
//! 2. `adjust` (9.2.3, 9.2.4): the boundary adjuster, one round per stage
//!    round; each round's units are its candidate box sets, each walking
//!    the test crossings in order until it has walked them all or can no
//!    longer reach the score it needs; its score the number that succeed.
//! 3. `crossings` (9.4): steps up and down, fences, trenches and slopes,
//!    walked by the normal walk alone, with the boxes before adjustment
//!    and with them after.
//!
//! The experiment's stages live in [`teacher`](crate::teacher) (9.1's
//! `teach`, first), `annotate`, `adjust` and `crossings`; its parameters and
//! [`Inputs`] in `params`, the helpers they share in `common`. This module
//! holds the [`EXPERIMENT`] and names what they make public.

use stage::{Experiment, erase};

use crate::params::EXPERIMENT_NAME;
use crate::teacher::Teach;

pub use crate::adjust::{Adjust, AdjustContext, Scored};
pub use crate::annotate::{
    Annotate, AnnotateContext, AnnotateOutput, AnnotatedState, DimensionTest,
};
pub use crate::crossings::{Crossings, CrossingsContext, CrossingsOutput, VARIANTS};
pub use crate::params::{Inputs, TeacherParams, VirtualEvaluationParams};

pub const EXPERIMENT: Experiment = Experiment {
    name: EXPERIMENT_NAME,
    section: "9.1-9.4 (figures 9.4-9.12)",
    requires: &["qualitative"],
    stages: &[
        erase::<Teach>(),
        erase::<Annotate>(),
        erase::<Adjust>(),
        erase::<Crossings>(),
    ],
    method: "The exemplars are chapter 8's successful crossings (`exemplars.toml`) and, for each \
             kind in `teacher.kinds` that chapter 8 crossed none of, the crossings of 9.1's teacher \
             (`virtual-evaluation/teach`, `teacher-exemplars.toml`; gaitfarm's teacher is the normal \
             search with the obstacle's profile in its goal: the free foot's height is measured \
             above the highest ground from under it to `teacher.profile-lead-m` ahead, and the hip \
             roll's goal is the roll that lifts the free foot to that ground; each of \
             `teacher.exemplars` walks per kind puts the obstacle at a random gap in \
             `teacher.gap-m`, and a crossing that replays as recorded is an exemplar; the learner \
             never sees the teacher's goal). Every state of a \
             crossing where the biped sees its obstacle (the ground between its feet and \
             `walk.look-ahead-m` ahead differs by more than `walk.detect-m` from the ground under \
             the support foot, 10.2's 2 mm) gets its standard successor: the first slice of the step \
             that the normal search (`search`, gaitfarm's beam search: the thesis's greedy search \
             walks from no start cell) plans from that state on flat ground with the crossing's goal; \
             where the beam finds no step end, the successor of least evaluation. Its VEF is the \
             qualitative difference, at θ = `threshold`, of the actual successor's inner state (η ζ θ \
             ψ φ) from the standard one's. The obstacle space's dimensions are the inner state, the \
             free foot's height, and each outer parameter of the obstacle (distance from the support \
             foot, height, width) whose change by `perturb-m` (a slope's gradient by \
             `perturb-gradient`) makes some exemplar's recorded torques not executable (9.2.1). Each \
             non-zero VEF carried by at least `min-states` states gets the box its states span \
             (9.2.2, bounds inclusive). The boundary adjuster (9.2.3, 9.2.4) runs in rounds on the \
             farm (`virtual-evaluation/adjust`, as many rounds as it needs up to `max-rounds`): its \
             score is the number of test crossings (a fence and steps up and down at each of \
             `test-positions-m`) that succeed, each candidate one unit walking them in order until \
             it has walked them all or can no longer reach the score it needs (while adjusting \
             bounds, the current boxes'; so a score below it is a lower bound); it first cuts overlapping \
             boxes apart along one bounded dimension they share (`overlap-cuts = \"best\"`, \
             gaitfarm's: the cut that crosses most, even when that is fewer than before; \
             `\"unaffected\"`, 9.2.4's reading: only a cut with which the crossings stay as many as \
             before, an overlap no cut keeps so being left), then, box by box, tries removing the \
             box (`remove-boxes`, gaitfarm's: 9.2.3 only adjusts a box's bounds and drops its \
             dimensions), dropping one of its bounds, or moving one bound a quarter of its width \
             inward (a move may not make a box overlap another it did not), and keeps the candidate \
             with at least as many successes and fewest bounding planes, then the narrowest; with \
             `compound-moves` (gaitfarm's) each round also tries every move of the last round's box \
             that scored as well as the one kept, all at once, kept only when preferred. The walker \
             walks normally outside every box and by the box's VEF inside it (9.1.2's \
             rule over the search's 27 commands; when none matches, the fewest mismatched \
             parameters, then the furthest), and adjusts step length by backtracking (9.3: back to \
             the last normal step, which is planned again at least \
             `walk.length-change` slices longer, then as much shorter; at most \
             `walk.max-backtracks` per walk). A normal step with no obstacle in sight is, with \
             `walk.normal = \"controller\"` (gaitfarm's), one execution of chapter 8's strong pair's \
             first gait (where the walks start) under gaitfarm's controller of chapter 7, when the \
             controller holds it: the execution completes, and the controller then holds \
             `walk.hold-check` more executions on flat ground (predicted with the model); otherwise \
             the normal search plans it. While an obstacle is in sight, and wherever the \
             normal search finds no step, it plans with a beam and candidate step ends \
             `walk.widen` (4) times wider (gaitfarm's: with the search's own beam of 20 it found no \
             step in front of most steps and fences, the narrow beam keeping only strides that run \
             into them; `widen = 1` is the plain search). A slope starts 20 mm ahead of the front foot and is \
             crossed with both feet 30 mm up it. The crossings of 9.4 are walked three ways: by the \
             normal walk alone (the variant `normal-search`: no boxes; its normal steps are the \
             gait's under the controller where that holds it and the search's otherwise, like every \
             walk's), with the boxes before adjustment and with them after; and a fourth time by \
             gaitfarm's terrain walker (`[terrain-walker]`, a departure: no boxes, the ground seen \
             within `sensing-range-m` ahead and planned on, the obstacle's profile in its goal, \
             which 9.1 gives only the teacher), reported as `terrain-walker.*` departure rows. \
             Departures: the normal search is gaitfarm's; with the defaults the adjuster may remove \
             a whole box and may cut an overlap apart at a cost in crossings (`remove-boxes = \
             false`, `overlap-cuts = \"unaffected\"` give 9.2.3's and 9.2.4's readings); the thesis learns from 10 step exemplars, \
             gaitfarm from every crossing chapter 8 made (fences, steps down, trenches and slopes) \
             and the teacher's (by default steps up, which chapter 8 never crossed); the teacher is gaitfarm's; the distance is to the nearest \
             unpassed obstacle of any kind (the thesis's distance-to-obstacle of 9.4.2).",
};
