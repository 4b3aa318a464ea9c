//! Switching between gaits (11.3.2): a switch from gait A into gait B
//! searches toward B's start posture until within a tolerance of it, then
//! executes B a number of times; a chain executes switches end to end, each
//! from the state the previous one really left. The successful direct
//! switches form a [`GaitGraph`]. Chapter 6's `gait-switching` experiment
//! measures the graph.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::gaits::{self, Gait};
use crate::search::Searcher;
use model::{Model, Terrain, Walker};

/// What a switch reads of its experiment's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchParams {
    /// Executions of the first gait of a chain before its first switch.
    pub lead_in: u64,
    /// Search steps a switch may take to get within `tolerance`.
    pub approach_steps: u64,
    /// Distance to the target gait's start (inner state space) below which
    /// the target gait takes over.
    pub tolerance: f64,
    /// Executions of the target gait that make a switch successful.
    pub confirm: u64,
}

/// One switch into a gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Leg {
    /// The target gait (index into the context's gaits).
    pub to: u32,
    /// The walker the switch started from.
    pub start: Walker,
    /// The torques of each approach step, one triple per slice.
    pub approach: Vec<Vec<[f64; 3]>>,
    /// The distance to the target's start after 0, 1, ... approach steps.
    pub distances: Vec<f64>,
    pub reached: bool,
    /// Executions of the target gait completed.
    pub confirmed: u64,
    /// `approach:<why>` (the search failed), `gait:<why>` (an execution of
    /// the target gait failed) or `end:<why>` (the last execution ended
    /// where no next step can start).
    pub failure: Option<String>,
    /// Where the switch ended (after the confirming executions).
    pub end: Walker,
}

impl Leg {
    pub fn succeeded(&self, confirm: u64) -> bool {
        self.reached && self.confirmed == confirm && self.failure.is_none()
    }
    pub fn outcome(&self, confirm: u64) -> String {
        match &self.failure {
            Some(f) => format!("failed-{f}"),
            None if !self.reached => "not-reached".into(),
            None if self.confirmed == confirm => "switched".into(),
            None => "unconfirmed".into(),
        }
    }
}

/// Executions of the first gait before the first switch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeadIn {
    pub executions: u64,
    pub failure: Option<String>,
}

/// A chain of gaits executed end to end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainRecord {
    /// The gaits, first to last (indices into the context's gaits).
    pub gaits: Vec<u32>,
    pub lead_in: LeadIn,
    /// One per switch attempted; the chain stops at the first that fails.
    pub legs: Vec<Leg>,
}

impl ChainRecord {
    pub fn succeeded(&self, confirm: u64) -> bool {
        self.lead_in.failure.is_none()
            && self.legs.len() + 1 == self.gaits.len()
            && self.legs.iter().all(|l| l.succeeded(confirm))
    }
    pub fn outcome(&self, confirm: u64, names: &[String]) -> String {
        if let Some(f) = &self.lead_in.failure {
            return format!("lead-in-failed:{f}");
        }
        match self.legs.iter().find(|l| !l.succeeded(confirm)) {
            None if self.succeeded(confirm) => "switched".into(),
            None => "incomplete".into(),
            Some(l) => format!(
                "switch into `{}`: {}",
                names[l.to as usize],
                l.outcome(confirm)
            ),
        }
    }
}

/// Switches from `from` into `gait` with `searcher` (toward `gait`'s start).
pub fn switch(
    model: &Model,
    terrain: &Terrain,
    searcher: &Searcher<'_>,
    to: u32,
    gait: &Gait,
    from: Walker,
    p: &SwitchParams,
) -> Leg {
    let target = gaits::inner(model, terrain, &gait.walker());
    let dist = |w: &Walker| gaits::distance(&target, &gaits::inner(model, terrain, w));
    let mut leg = Leg {
        to,
        start: from,
        approach: Vec::new(),
        distances: Vec::new(),
        reached: false,
        confirmed: 0,
        failure: None,
        end: from,
    };
    let mut w = from;
    for i in 0..=p.approach_steps {
        let d = dist(&w);
        leg.distances.push(d);
        if d < p.tolerance {
            leg.reached = true;
            break;
        }
        if i == p.approach_steps {
            break;
        }
        match searcher.step(&w) {
            Ok(s) => {
                leg.approach.push(
                    s.commands
                        .iter()
                        .map(|&c| searcher.commands[c as usize].u)
                        .collect(),
                );
                w = s.end;
            }
            Err(f) => {
                leg.failure = Some(format!("approach:{}", f.name()));
                leg.end = w;
                return leg;
            }
        }
    }
    if leg.reached {
        let commands = gait.commands();
        for _ in 0..p.confirm {
            match gaits::execute(model, terrain, &w, &commands) {
                Ok(n) => {
                    w = n;
                    leg.confirmed += 1;
                }
                Err(f) => {
                    leg.failure = Some(format!("gait:{}", f.name()));
                    break;
                }
            }
        }
        // The switch leaves the biped able to take its next step.
        if leg.failure.is_none()
            && let Err(f) = gaits::start_step(model, terrain, &w)
        {
            leg.failure = Some(format!("end:{}", f.name()));
        }
    }
    leg.end = w;
    leg
}

/// Executes `chain` (indices into `gaits`; `searchers[i]` searches toward
/// `gaits[i]`'s start) from the first gait's start: its lead-in, then each
/// switch from the state the previous one ended in.
pub fn execute_chain(
    model: &Model,
    terrain: &Terrain,
    gaits: &[Gait],
    searchers: &[Searcher<'_>],
    chain: &[u32],
    p: &SwitchParams,
) -> ChainRecord {
    let first = &gaits[chain[0] as usize];
    let mut w = first.walker();
    let mut rec = ChainRecord {
        gaits: chain.to_vec(),
        lead_in: LeadIn {
            executions: 0,
            failure: None,
        },
        legs: Vec::new(),
    };
    let commands = first.commands();
    for _ in 0..p.lead_in {
        match gaits::execute(model, terrain, &w, &commands) {
            Ok(n) => {
                w = n;
                rec.lead_in.executions += 1;
            }
            Err(f) => {
                rec.lead_in.failure = Some(f.name());
                return rec;
            }
        }
    }
    for &to in &chain[1..] {
        let leg = switch(
            model,
            terrain,
            &searchers[to as usize],
            to,
            &gaits[to as usize],
            w,
            p,
        );
        let ok = leg.succeeded(p.confirm);
        w = leg.end;
        rec.legs.push(leg);
        if !ok {
            break;
        }
    }
    rec
}

/// The successful direct switches between the library's gaits.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GaitGraph {
    pub gaits: Vec<String>,
    /// Every ordered pair tried: (from, to, switched), indices into `gaits`.
    pub edges: Vec<(u32, u32, bool)>,
}

impl GaitGraph {
    /// The shortest chain of successful switches from `from` to `to`
    /// (breadth first, neighbours in library order), both included.
    pub fn path(&self, from: u32, to: u32) -> Option<Vec<u32>> {
        let n = self.gaits.len();
        let mut prev: Vec<Option<u32>> = vec![None; n];
        let mut seen = vec![false; n];
        let mut queue = VecDeque::from([from]);
        seen[from as usize] = true;
        while let Some(a) = queue.pop_front() {
            if a == to {
                let mut path = vec![to];
                let mut x = to;
                while let Some(p) = prev[x as usize] {
                    path.push(p);
                    x = p;
                }
                path.reverse();
                return Some(path);
            }
            let mut next: Vec<u32> = self
                .edges
                .iter()
                .filter(|e| e.0 == a && e.2 && !seen[e.1 as usize])
                .map(|e| e.1)
                .collect();
            next.sort_unstable();
            for b in next {
                seen[b as usize] = true;
                prev[b as usize] = Some(a);
                queue.push_back(b);
            }
        }
        None
    }
    pub fn direct(&self, from: u32, to: u32) -> Option<bool> {
        self.edges
            .iter()
            .find(|e| e.0 == from && e.1 == to)
            .map(|e| e.2)
    }
}
