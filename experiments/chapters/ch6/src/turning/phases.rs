//! A turning walk: its phases, its steps, [`turn`], which walks it, and
//! [`turned`], whether it turned.

use serde::{Deserialize, Serialize};

use model::{Model, Terrain, Walker};
use skills::gaits::{self, Gait};
use skills::search::Searcher;

use super::TurningParams;

/// A part of the turning walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// Walking with the from-gait's search.
    Walk,
    /// Searching toward the to-gait's start posture.
    Approach,
    /// Walking with the to-gait's search.
    After,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Walk => "walk",
            Phase::Approach => "approach",
            Phase::After => "after",
        }
    }
}

/// One step of a turning walk.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TurnStep {
    pub phase: Phase,
    /// World x and y of the step's support foot, m.
    pub foot: [f64; 2],
    /// Distance to the to-gait's start at the step's end.
    pub distance: f64,
}

/// A turning walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TurnRecord {
    pub steps: Vec<TurnStep>,
    /// Approach steps after which the state was within the tolerance;
    /// `None` when it never was.
    pub reached_after: Option<u64>,
    pub failure: Option<(Phase, String)>,
}

impl TurnRecord {
    /// Net x displacement of the support foot over `phase`, m: from the
    /// last footstep before it to its last footstep (from the start foot at
    /// x = `x0` when no step precedes it).
    pub fn displacement(&self, phase: Phase, x0: f64) -> f64 {
        let mut before = x0;
        let mut last = None;
        for s in &self.steps {
            if s.phase == phase {
                last = Some(s.foot[0]);
            } else if last.is_none() {
                before = s.foot[0];
            }
        }
        last.map_or(0.0, |l| l - before)
    }
    pub fn count(&self, phase: Phase) -> usize {
        self.steps.iter().filter(|s| s.phase == phase).count()
    }
}

/// The searches and targets of one turn.
#[derive(Debug)]
pub struct Turn<'a> {
    /// The from-gait's search, its goal from the start.
    pub walk: &'a Searcher<'a>,
    /// The search toward the to-gait's start posture.
    pub approach: &'a Searcher<'a>,
    /// The to-gait's search.
    pub after: &'a Searcher<'a>,
    /// The to-gait (its start is the approach's target).
    pub to: &'a Gait,
}

/// Walks `p.walk_steps`, approaches the to-gait's start until within
/// `p.tolerance` (at most `p.approach_steps`), then walks `p.after_steps`,
/// all from `start` in the world frame.
pub fn turn(
    model: &Model,
    terrain: &Terrain,
    t: &Turn<'_>,
    start: Walker,
    p: &TurningParams,
) -> TurnRecord {
    let target = gaits::inner(model, terrain, &t.to.walker());
    let dist = |w: &Walker| gaits::distance(&target, &gaits::inner(model, terrain, w));
    let mut rec = TurnRecord {
        steps: Vec::new(),
        reached_after: None,
        failure: None,
    };
    let mut w = start;
    let go = |searcher: &Searcher<'_>, phase: Phase, w: &mut Walker, rec: &mut TurnRecord| {
        match searcher.step(w) {
            Ok(s) => {
                // The step's support foot: where the exchange put it.
                rec.steps.push(TurnStep {
                    phase,
                    foot: [s.end.foot[0], s.end.foot[1]],
                    distance: dist(&s.end),
                });
                *w = s.end;
                true
            }
            Err(f) => {
                rec.failure = Some((phase, f.name()));
                false
            }
        }
    };
    for _ in 0..p.walk_steps {
        if !go(t.walk, Phase::Walk, &mut w, &mut rec) {
            return rec;
        }
    }
    for i in 0..=p.approach_steps {
        if dist(&w) < p.tolerance {
            rec.reached_after = Some(i);
            break;
        }
        if i == p.approach_steps {
            break;
        }
        if !go(t.approach, Phase::Approach, &mut w, &mut rec) {
            return rec;
        }
    }
    for _ in 0..p.after_steps {
        if !go(t.after, Phase::After, &mut w, &mut rec) {
            return rec;
        }
    }
    rec
}

/// A turn succeeded: no failure, the target reached, the walk before and
/// after complete, and the two walks' net displacements in the directions
/// of their gaits.
pub fn turned(r: &TurnRecord, from: &Gait, to: &Gait, p: &TurningParams) -> bool {
    r.failure.is_none()
        && r.reached_after.is_some()
        && r.count(Phase::Walk) as u64 == p.walk_steps
        && r.count(Phase::After) as u64 == p.after_steps
        && r.displacement(Phase::Walk, 0.0) * from.direction.sign() > 0.0
        && r.displacement(Phase::After, 0.0) * to.direction.sign() > 0.0
}
