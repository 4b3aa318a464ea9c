//! Gaits that lift the foot: a hill-climbing search over gaits for foot
//! height, with the modifications of 8.1.1 as its operators.
//!
//! The gait library's steps barely lift the free foot (the beam search's
//! goal asks for a step end, not for clearance). The thesis's "strong" and
//! "weak" pairs lift it about 10 mm and 6 mm (8.2.1). From each forward
//! base gait (its recorded commands, which are codes) the climb evaluates
//! every modification on flat ground, keeps those that are executable under
//! the crossing sink limit and still step forward by `min-step-m`, and
//! moves to the one whose swinging foot rises highest, until none rises
//! higher or `max-depth` is reached. Every executable gait it evaluated is
//! in the pool; the strong and weak gaits are the pool's gaits whose peak
//! clearance is nearest `strong-m` and `weak-m`. The second gait of a pair
//! is found the same way from where the first one ends (its bases: the
//! first gait and every base gait), so the pair steps with both legs.

use serde::{Deserialize, Serialize};

use super::codes::{CodeTable, Codes};
use super::crossing::execute;
use super::modify::{Modification, successors};
use crate::gaits::{Direction, Gait};
use model::{Model, Terrain, Walker};

model::params! {
    #[derive(Copy)]
    pub struct LiftParams {
        /// Peak clearance of a strong gait, m (8.2.1: about 10 mm).
        strong_m: f64 = 0.010, real(0.0, 0.1);
        /// Peak clearance of a weak gait, m (8.2.1: about 6 mm).
        weak_m: f64 = 0.006, real(0.0, 0.1);
        /// A lifting gait must still move its foot forward this far, m.
        min_step_m: f64 = 0.005, real(-0.3, 0.3);
        /// Climbing steps at most.
        max_depth: u64 = 40, count(0, 1000);
        /// A lifting gait has at most this many slices.
        max_slices: u64 = 12, count(1, 30);
    }
}

/// A lifting gait found by the climb.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lifted {
    pub codes: Vec<Codes>,
    /// Index of the base it was climbed from.
    pub base: usize,
    pub path: Vec<Modification>,
    /// Peak and lowest clearance of the swinging foot, m.
    pub peak_m: f64,
    pub low_m: f64,
    /// The swinging foot's forward displacement, m.
    pub step_m: f64,
    /// The walker at the step's end.
    pub end: Walker,
}

/// One climb: the pool of executable gaits it evaluated, and the peak
/// reached at each depth of its path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Climb {
    pub pool: Vec<Lifted>,
    /// Peak clearance of the climb's gait at each depth, m (depth 0: the base).
    pub path_peaks_m: Vec<f64>,
}

/// Climbs from `base` executed from `before` on `terrain`.
pub fn climb(
    model: &Model,
    terrain: &Terrain,
    table: &CodeTable,
    before: &Walker,
    base: (usize, &[Codes]),
    p: &LiftParams,
) -> Climb {
    let try_gait = |codes: Vec<Codes>, path: Vec<Modification>| {
        let e = execute(model, terrain, table, before, &codes);
        match e.result {
            Ok(end) if e.value >= p.min_step_m => Some(Lifted {
                codes,
                base: base.0,
                path,
                peak_m: e.peak_m,
                low_m: e.low_m,
                step_m: e.value,
                end,
            }),
            _ => None,
        }
    };
    let Some(mut current) = try_gait(base.1.to_vec(), Vec::new()) else {
        return Climb {
            pool: Vec::new(),
            path_peaks_m: Vec::new(),
        };
    };
    let mut pool = vec![current.clone()];
    let mut peaks = vec![current.peak_m];
    let mut seen = std::collections::BTreeSet::from([current.codes.clone()]);
    for _ in 0..p.max_depth {
        let mut best: Option<Lifted> = None;
        for (m, codes) in successors(&current.codes, p.max_slices as usize) {
            if !seen.insert(codes.clone()) {
                continue;
            }
            let mut path = current.path.clone();
            path.push(m);
            if let Some(l) = try_gait(codes, path) {
                if best.as_ref().is_none_or(|b| l.peak_m > b.peak_m) {
                    best = Some(l.clone());
                }
                pool.push(l);
            }
        }
        match best {
            Some(b) if b.peak_m > current.peak_m => {
                peaks.push(b.peak_m);
                current = b;
            }
            _ => break,
        }
    }
    Climb {
        pool,
        path_peaks_m: peaks,
    }
}

/// The gait of `pool` whose peak is nearest `target_m` (ties: the
/// shallower, then the earlier).
pub fn nearest(pool: &[Lifted], target_m: f64) -> Option<&Lifted> {
    pool.iter()
        .enumerate()
        .min_by(|(i, a), (j, b)| {
            (a.peak_m - target_m)
                .abs()
                .total_cmp(&(b.peak_m - target_m).abs())
                .then(a.path.len().cmp(&b.path.len()))
                .then(i.cmp(j))
        })
        .map(|(_, l)| l)
}

/// A gait the lift climbs from: a forward step of the library, as codes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Base {
    pub name: String,
    pub start: model::BipedState,
    pub codes: Vec<Codes>,
    pub table: CodeTable,
}

/// A strong or weak pair: the first gait from its start, the second from
/// where the first ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    pub strength: String,
    pub base: String,
    pub start: model::BipedState,
    pub table: CodeTable,
    pub first: Lifted,
    pub second: Lifted,
}

impl Pair {
    /// The pair's first gait as a [`Gait`] from the pair's start, for
    /// gaitfarm's controller (chapter 8's transfer, chapter 10's courses).
    pub fn first_gait(&self) -> Gait {
        let commands: Vec<[f64; 3]> = self
            .table
            .commands(&self.first.codes)
            .iter()
            .map(|u| u.u)
            .collect();
        Gait {
            name: format!("{}-first", self.strength),
            direction: Direction::Forward,
            selection: format!("the {} pair's first gait", self.strength),
            search: String::new(),
            cell: 0,
            step: 0,
            start: self.start,
            recorded: commands.clone(),
            commands,
            linearised: false,
            step_length_m: self.first.step_m,
            recorded_repeats: 0,
            repeats: 0,
        }
    }
}

/// What chapter 8 hands to later stages.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct QualitativeArtifacts {
    /// The first gaits of the strong and weak pairs, with their bases.
    pub firsts: Vec<Option<(usize, Lifted)>>,
    pub bases: Vec<Base>,
    pub pairs: Vec<Option<Pair>>,
    /// Every successful crossing (chapter 9's examples).
    pub exemplars: Option<super::exemplars::ExemplarLibrary>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaits::testing::gait_from_walk;
    use model::ModelParams;

    #[test]
    fn the_climb_only_rises_and_its_pool_holds_only_forward_executable_gaits() {
        let mut mp = ModelParams::default();
        mp.contact.max_sink_m = mp.contact.crossing_max_sink_m;
        let model = Model::new(mp);
        let table = CodeTable::new(&mp, Some([0.0, 0.657, 0.0]));
        let g = gait_from_walk(189, 3);
        let codes = table
            .codes(&g.recorded)
            .expect("the search's torques are codes");
        let p = LiftParams {
            min_step_m: -1.0,
            max_depth: 6,
            ..LiftParams::default()
        };
        let flat = Terrain::flat();
        let start = g.walker();
        let cl = climb(&model, &flat, &table, &start, (0, &codes), &p);
        if cl.pool.is_empty() {
            // The recorded step is not executable under the crossing limit.
            assert!(!execute(&model, &flat, &table, &start, &codes).executable());
            return;
        }
        assert!(
            cl.path_peaks_m.windows(2).all(|w| w[1] > w[0]),
            "{:?}",
            cl.path_peaks_m
        );
        assert!(cl.path_peaks_m.len() <= 7);
        for l in &cl.pool {
            let e = execute(&model, &flat, &table, &start, &l.codes);
            assert!(e.executable());
            assert_eq!((e.peak_m, e.value), (l.peak_m, l.step_m));
            assert!(l.low_m >= -mp.contact.crossing_max_sink_m);
        }
        let best = cl.path_peaks_m.last().unwrap();
        assert!(cl.pool.iter().all(|l| l.peak_m <= *best));
        let t = 0.004;
        let n = nearest(&cl.pool, t).unwrap();
        assert!(
            cl.pool
                .iter()
                .all(|l| (l.peak_m - t).abs() >= (n.peak_m - t).abs())
        );
    }
}
