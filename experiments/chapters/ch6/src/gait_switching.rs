//! 11.3.2: switching between gaits, directly and through intermediate gaits.
//!
//! The nodes are the library's gaits. A switch from gait A to gait B starts
//! in A (A executed `lead-in` times from its start), searches toward B's
//! start posture until within `tolerance` of it (at most `approach-steps`
//! steps), then executes B `confirm` times; it succeeds when all of that
//! completes without failure. The successful direct switches are the edges
//! of a graph; for every pair whose direct switch failed, the shortest path
//! in the graph is executed end to end (each switch from the state the
//! previous one really left) to see whether the chain works.

use skills::switching::{ChainRecord, GaitGraph, SwitchParams, execute_chain};

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::gaits::{GAIT_NAMES, Gait, named_gaits};
use skills::search::weights_for;
use skills::search::{SearchParams, Searcher};
use stage::{
    Artifacts, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    erase,
};

/// What `gait-switching` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub gait_switching: GaitSwitchingParams,
}

model::params! {
    pub struct GaitSwitchingParams {
        /// The graph's nodes, by library name.
        gaits: Vec<String> = GAIT_NAMES.map(String::from).to_vec();
        /// The search toward a gait's start posture (a name in `[searches]`;
        /// its goal is replaced).
        search: String = "gaitfarm".into();
        /// Executions of the first gait before the first switch.
        lead_in: u64 = 1, count(0, 1000);
        /// Search steps a switch may take to get within `tolerance`.
        approach_steps: u64 = 8, count(0, 1000);
        /// Distance to the target gait's start (inner state space) below which
        /// the target gait takes over.
        tolerance: f64 = 0.05, real(0.0, 100.0);
        /// Executions of the target gait that make a switch successful.
        confirm: u64 = 1, count(1, 1000);
        /// The thesis's chain (11.3.2), executed whatever the graph says.
        thesis_chain: Vec<String> = ["fast-forward", "regular-forward", "regular-backward", "fast-backward"] .map(String::from) .to_vec();
    }
    check(p, c, searches: &std::collections::BTreeMap<String, SearchParams>) {
        c.count("gaits", p.gaits.len() as u64, 0, 100);
        c.custom(
            "search",
            searches.contains_key(&p.search),
            &format!("no search `{}` in [searches]", p.search),
        );
        c.count("thesis-chain", p.thesis_chain.len() as u64, 0, 100);
        for (i, g) in p.thesis_chain.iter().enumerate() {
            c.custom(
                &format!("thesis-chain[{i}]"),
                p.gaits.contains(g),
                &format!("`{g}` is not one of `gaits`"),
            );
        }
    }
}

impl GaitSwitchingParams {
    /// What a switch reads of these parameters.
    pub fn switch_params(&self) -> SwitchParams {
        SwitchParams {
            lead_in: self.lead_in,
            approach_steps: self.approach_steps,
            tolerance: self.tolerance,
            confirm: self.confirm,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: GaitSwitchingParams,
    search: SearchParams,
    weights: [f64; 7],
    model: model::ModelParams,
    gaits: Vec<Gait>,
    missing: Vec<String>,
    /// The chains to execute: two gaits for the edges stage.
    chains: Vec<Vec<u32>>,
    /// Why each chain is run (chains stage).
    kinds: Vec<String>,
    graph: GaitGraph,
}

impl Context {
    fn names(&self) -> Vec<String> {
        self.gaits.iter().map(|g| g.name.clone()).collect()
    }
    fn run(&self, chain: &[u32]) -> ChainRecord {
        let model = Model::new(self.model);
        let terrain = Terrain::flat();
        let searchers: Vec<Searcher<'_>> = self
            .gaits
            .iter()
            .map(|g| g.searcher_toward_start(&model, &terrain, &self.search, self.weights))
            .collect();
        execute_chain(
            &model,
            &terrain,
            &self.gaits,
            &searchers,
            chain,
            &self.params.switch_params(),
        )
    }
    fn chain_name(&self, chain: &[u32]) -> String {
        chain
            .iter()
            .map(|&i| self.gaits[i as usize].name.as_str())
            .collect::<Vec<_>>()
            .join(" -> ")
    }
}

fn context(m: &Inputs, a: &Artifacts) -> Context {
    let p = m.gait_switching.clone();
    let search = m.searches[&p.search].clone();
    let survival = a.weights.as_ref().map_or([1.0; 7], |w| w.inner7());
    let (gaits, missing) = named_gaits(a.gaits.as_ref(), &p.gaits);
    Context {
        weights: weights_for(&search.weights, survival),
        search,
        params: p,
        model: m.model,
        graph: GaitGraph {
            gaits: gaits.iter().map(|g| g.name.clone()).collect(),
            edges: Vec::new(),
        },
        gaits,
        missing,
        chains: Vec::new(),
        kinds: Vec::new(),
    }
}

/// Stage 1: every direct switch.
#[derive(Debug)]
pub struct Edges;

impl TypedStage for Edges {
    type Inputs = Inputs;
    type Context = Context;
    type Output = ChainRecord;
    const KEY: StageKey = StageKey {
        experiment: "gait-switching",
        stage: "edges",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let mut c = context(m, a);
        let n = c.gaits.len() as u32;
        c.chains = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| vec![i, j]))
            .collect();
        c
    }
    fn units(c: &Context) -> u64 {
        c.chains.len() as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> ChainRecord {
        c.run(&c.chains[unit as usize])
    }
    fn gather(c: &Context, edges: Vec<ChainRecord>, a: &mut Artifacts, out: &mut StageOutput) {
        let p = &c.params;
        let names = c.names();
        let mut nodes = Table::new(
            "gait-switching-gaits",
            &["gait", "direction", "step_length_mm", "repeats", "cell"],
        );
        for g in &c.gaits {
            nodes.push(vec![
                g.name.as_str().into(),
                g.direction.name().into(),
                (1000.0 * g.step_length_m).into(),
                g.repeats.into(),
                g.cell.into(),
            ]);
        }
        let mut table = Table::new(
            "gait-switching-edges",
            &[
                "from",
                "to",
                "outcome",
                "lead_in_executions",
                "approach_steps",
                "start_distance",
                "closest_distance",
                "confirmed",
            ],
        );
        let mut graph = c.graph.clone();
        for e in &edges {
            let (from, to) = (e.gaits[0], e.gaits[1]);
            let ok = e.succeeded(p.confirm);
            graph.edges.push((from, to, ok));
            let leg = e.legs.first();
            let dists = leg.map_or(&[][..], |l| &l.distances[..]);
            table.push(vec![
                names[from as usize].as_str().into(),
                names[to as usize].as_str().into(),
                e.outcome(p.confirm, &names).into(),
                e.lead_in.executions.into(),
                leg.map_or(0, |l| l.approach.len()).into(),
                dists.first().copied().unwrap_or(f64::NAN).into(),
                dists
                    .iter()
                    .copied()
                    .reduce(f64::min)
                    .unwrap_or(f64::NAN)
                    .into(),
                leg.map_or(0, |l| l.confirmed).into(),
            ]);
        }
        if !c.missing.is_empty() {
            out.notes.push(format!(
                "The gait library has no {}: the graph is over the other gaits.",
                c.missing
                    .iter()
                    .map(|m| format!("`{m}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        let ok = graph.edges.iter().filter(|e| e.2).count();
        out.notes.push(format!(
            "{ok} of the {} direct switches between {} gaits succeed (within {} search steps to \
             within {} of the target's start, then {} of the target gait).",
            graph.edges.len(),
            c.gaits.len(),
            p.approach_steps,
            p.tolerance,
            match p.confirm {
                1 => "one execution".to_owned(),
                n => format!("{n} executions"),
            }
        ));
        if !c.gaits.is_empty() {
            out.figures.push(graph_figure(&c.gaits, &graph));
        }
        out.tables.push(nodes);
        out.tables.push(table);
        a.gait_graph = Some(graph);
    }
}

/// Stage 2: the chains through the graph, executed end to end.
#[derive(Debug)]
pub struct Chains;

impl TypedStage for Chains {
    type Inputs = Inputs;
    type Context = Context;
    type Output = ChainRecord;
    const KEY: StageKey = StageKey {
        experiment: "gait-switching",
        stage: "chains",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let mut c = context(m, a);
        // The edges stage's graph, over this context's gaits (same
        // manifest, same library); without it, no chains.
        let graph = a
            .gait_graph
            .clone()
            .filter(|g| g.gaits == c.graph.gaits)
            .unwrap_or_else(|| c.graph.clone());
        for &(from, to, ok) in &graph.edges {
            if ok {
                continue;
            }
            if let Some(path) = graph.path(from, to) {
                c.chains.push(path);
                c.kinds.push("graph".into());
            }
        }
        let index = |n: &String| c.gaits.iter().position(|g| &g.name == n).map(|i| i as u32);
        let thesis: Option<Vec<u32>> = c.params.thesis_chain.iter().map(index).collect();
        if let Some(t) = thesis.filter(|t| t.len() >= 2) {
            match c.chains.iter().position(|x| *x == t) {
                Some(i) => c.kinds[i] = "graph, thesis".into(),
                None => {
                    c.chains.push(t);
                    c.kinds.push("thesis".into());
                }
            }
        }
        c.graph = graph;
        c
    }
    fn units(c: &Context) -> u64 {
        c.chains.len() as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> ChainRecord {
        c.run(&c.chains[unit as usize])
    }
    fn gather(c: &Context, chains: Vec<ChainRecord>, _: &mut Artifacts, out: &mut StageOutput) {
        let p = &c.params;
        let names = c.names();
        let mut legs = Table::new(
            "gait-switching-chain-legs",
            &[
                "chain",
                "leg",
                "from",
                "to",
                "outcome",
                "approach_steps",
                "start_distance",
                "closest_distance",
                "confirmed",
            ],
        );
        let mut table = Table::new(
            "gait-switching-chains",
            &["chain", "why", "outcome", "forward_mm"],
        );
        for (i, r) in chains.iter().enumerate() {
            let name = c.chain_name(&c.chains[i]);
            for (k, l) in r.legs.iter().enumerate() {
                legs.push(vec![
                    name.as_str().into(),
                    (k + 1).into(),
                    names[r.gaits[k] as usize].as_str().into(),
                    names[l.to as usize].as_str().into(),
                    l.outcome(p.confirm).into(),
                    l.approach.len().into(),
                    l.distances.first().copied().unwrap_or(f64::NAN).into(),
                    l.distances
                        .iter()
                        .copied()
                        .reduce(f64::min)
                        .unwrap_or(f64::NAN)
                        .into(),
                    l.confirmed.into(),
                ]);
            }
            let end = r.legs.last().map_or(0.0, |l| l.end.foot[0]);
            table.push(vec![
                name.as_str().into(),
                c.kinds[i].as_str().into(),
                r.outcome(p.confirm, &names).into(),
                (1000.0 * end).into(),
            ]);
        }
        // Direct vs chained, per ordered pair.
        let mut pairs = Table::new(
            "gait-switching-pairs",
            &["from", "to", "direct", "graph_path", "chain"],
        );
        let chain_of = |path: &[u32]| c.chains.iter().position(|x| x == path).map(|i| &chains[i]);
        let (mut failed_direct, mut rescued) = (0, 0);
        for &(from, to, ok) in &c.graph.edges {
            let path = if ok { None } else { c.graph.path(from, to) };
            let chained = path.as_deref().and_then(chain_of);
            if !ok {
                failed_direct += 1;
                rescued += usize::from(chained.is_some_and(|r| r.succeeded(p.confirm)));
            }
            pairs.push(vec![
                names[from as usize].as_str().into(),
                names[to as usize].as_str().into(),
                if ok { "switched" } else { "failed" }.into(),
                if ok {
                    "direct".to_owned()
                } else {
                    path.as_deref()
                        .map_or("none".to_owned(), |x| c.chain_name(x))
                }
                .into(),
                match (ok, chained) {
                    (true, _) => "-".to_owned(),
                    (false, None) => "no path".to_owned(),
                    (false, Some(r)) => r.outcome(p.confirm, &names),
                }
                .into(),
            ]);
        }
        if !c.graph.edges.is_empty() {
            out.notes.push(format!(
                "Of the {failed_direct} ordered pairs whose direct switch failed, the graph has a \
                 path for {} and {rescued} of those chains work when executed end to end.",
                c.chains
                    .iter()
                    .zip(&c.kinds)
                    .filter(|(_, k)| k.starts_with("graph"))
                    .count()
            ));
        }
        out.notes.extend(thesis_note(c, &chains));
        out.tables.push(pairs);
        out.tables.push(table);
        out.tables.push(legs);
    }
}

/// What became of the thesis's example (11.3.2).
fn thesis_note(c: &Context, chains: &[ChainRecord]) -> Option<String> {
    let p = &c.params;
    let names = c.names();
    let index = |n: &String| c.gaits.iter().position(|g| &g.name == n).map(|i| i as u32);
    let (Some(first), Some(last)) = (
        p.thesis_chain.first().and_then(index),
        p.thesis_chain.last().and_then(index),
    ) else {
        return Some(format!(
            "The thesis's example chain ({}) cannot be tried: the library lacks some of its gaits.",
            p.thesis_chain.join(" -> ")
        ));
    };
    let direct = c.graph.direct(first, last);
    let i = c.kinds.iter().position(|k| k.contains("thesis"))?;
    let r = &chains[i];
    Some(format!(
        "The thesis's example: the direct switch `{}` -> `{}` failed there; here it {}. The chain \
         {} (which succeeded in the thesis) here: {}.",
        names[first as usize],
        names[last as usize],
        match direct {
            Some(true) => "succeeds",
            Some(false) => "fails too",
            None => "was not tried",
        },
        c.chain_name(&c.chains[i]),
        r.outcome(p.confirm, &names)
    ))
}

/// The graph as an arc diagram: the gaits on a line in the order of their
/// step length, each successful switch an arc from its source to its
/// target with an arrowhead there, above the line when the target has the
/// longer step, below when it has the shorter, so both directions of a
/// pair show.
fn graph_figure(gaits: &[Gait], graph: &GaitGraph) -> Figure {
    let mut order: Vec<usize> = (0..gaits.len()).collect();
    order.sort_by(|&a, &b| gaits[a].step_length_m.total_cmp(&gaits[b].step_length_m));
    let mut rank = vec![0.0; gaits.len()];
    for (r, &g) in order.iter().enumerate() {
        rank[g] = r as f64;
    }
    let mut series = Vec::new();
    for &(a, b, ok) in &graph.edges {
        if !ok {
            continue;
        }
        let (xa, xb) = (rank[a as usize], rank[b as usize]);
        let (c, r) = ((xa + xb) / 2.0, (xb - xa) / 2.0);
        let up = if xb > xa { 1.0 } else { -1.0 };
        // Half an ellipse from a (t = π) to b (t = 0), stopping short of b.
        let at = |t: f64| (c - r * t.cos(), up * 0.7 * r.abs() * t.sin());
        let steps = 24;
        let end = 0.12;
        let mut points: Vec<(f64, f64)> = (0..=steps)
            .map(|i| {
                let t =
                    std::f64::consts::PI - (std::f64::consts::PI - end) * i as f64 / steps as f64;
                at(t)
            })
            .collect();
        let tip = at(end);
        let prev = at(end + 0.05);
        let (dx, dy) = (tip.0 - prev.0, tip.1 - prev.1);
        let len = (dx * dx + dy * dy).sqrt().max(1e-12);
        let (ux, uy) = (dx / len, dy / len);
        let head = |s: f64| {
            (
                tip.0 - 0.12 * ux + s * 0.06 * uy,
                tip.1 - 0.12 * uy - s * 0.06 * ux,
            )
        };
        points.extend([head(1.0), tip, head(-1.0)]);
        series.push(Series {
            label: String::new(),
            style: SeriesStyle::Line,
            points,
        });
    }
    // An invisible point above the arcs keeps the legend (upper right)
    // clear of them.
    let rmax = (gaits.len().max(2) - 1) as f64 / 2.0;
    series.push(Series {
        label: String::new(),
        style: SeriesStyle::Line,
        points: vec![(0.0, 1.1 * rmax)],
    });
    for &g in &order {
        series.push(Series {
            label: format!(
                "{} {} ({:+.1} mm)",
                rank[g],
                gaits[g].name,
                1000.0 * gaits[g].step_length_m
            ),
            style: SeriesStyle::Squares,
            points: vec![(rank[g], 0.0)],
        });
    }
    Figure {
        name: "gait-switching-graph".into(),
        title: "11.3.2: the direct switches that succeed".into(),
        x_label: "gait, in the order of its step length (see the legend)".into(),
        y_label: "arcs above: to a longer step; below: to a shorter".into(),
        series,
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "gait-switching",
    section: "11.3.2",
    requires: &["linearise"],
    stages: &[erase::<Edges>(), erase::<Chains>()],
    method: "The nodes are the library's gaits (the thesis's \"slow\" gaits are the regular \
             ones). A switch from A to B: from A's start, A is executed `lead-in` times; then \
             gaitfarm's beam search, its goal replaced by B's start posture, steps until the \
             inner-state distance to B's start is below `tolerance` (at most `approach-steps` \
             steps; zero steps when already close); then B is executed `confirm` times. The \
             switch succeeds when nothing failed, B's executions completed and the last of them \
             ended where a next step can start (the free foot in the exchange window). Every ordered pair \
             is tried directly; the successes are the graph's edges. For each pair whose direct \
             switch failed, the shortest path in the graph (breadth first) is executed end to \
             end: the first gait's lead-in, then each switch from the state the previous switch \
             really ended in (after its confirming executions), so a chain can fail where each of \
             its edges succeeded on its own. The thesis's chain fast-forward -> regular-forward -> \
             regular-backward -> fast-backward is executed whatever the graph says. Lead-in and \
             confirmation are both one execution: a chain then leaves each gait one execution after \
             arriving in it, as the edge test leaves its first gait one execution after its start, \
             and a gait that fails on its second execution even from its own start (the fastest \
             gaits can) stays reachable. Departures: the thesis builds a spanning tree of behaviours \
             and gives no criteria for a switch; these (tolerance, confirmation, lead-in) are this \
             project's.",
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::turning::tests::backward_gait;
    use model::{ModelParams, Walker};
    use skills::gaits;
    use skills::gaits::testing::gait_from_walk;
    use skills::search::default_searches;

    fn library() -> Vec<Gait> {
        let s = default_searches();
        let mut gs = vec![
            gait_from_walk(189, 10),
            gait_from_walk(280, 6),
            backward_gait(&s["gaitfarm-backward"], 189, 10),
            backward_gait(&s["gaitfarm-backward"], 280, 10),
        ];
        for (i, g) in gs.iter_mut().enumerate() {
            g.name = format!("g{i}");
        }
        gs
    }

    /// Replays a chain's record with nothing but gait executions: the
    /// lead-in, then per leg the recorded approach steps and the target
    /// gait's confirming executions, each from where the last ended.
    fn replay(model: &Model, terrain: &Terrain, gaits: &[Gait], r: &ChainRecord) -> Vec<Walker> {
        let cmds = |c: &[[f64; 3]]| c.iter().map(|&u| model::Command { u }).collect::<Vec<_>>();
        let first = &gaits[r.gaits[0] as usize];
        let mut w = first.walker();
        for _ in 0..r.lead_in.executions {
            w = gaits::execute(model, terrain, &w, &first.commands()).unwrap();
        }
        let mut ends = Vec::new();
        for l in &r.legs {
            assert_eq!(l.start, w, "a switch starts where the last one ended");
            for step in &l.approach {
                w = gaits::execute(model, terrain, &w, &cmds(step)).unwrap();
            }
            for _ in 0..l.confirmed {
                w = gaits::execute(model, terrain, &w, &gaits[l.to as usize].commands()).unwrap();
            }
            ends.push(w);
        }
        ends
    }

    /// A path found in the graph is executed in the simulator from the
    /// first gait's start, each switch from the state the previous one
    /// really left; its record replays exactly, its first switch is the
    /// direct edge's, and its outcome is what the replay shows.
    #[test]
    fn a_switching_path_found_in_the_graph_is_executable_in_the_simulator() {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let gs = library();
        let search = SearchParams::gaitfarm();
        let searchers: Vec<Searcher<'_>> = gs
            .iter()
            .map(|g| g.searcher_toward_start(&model, &terrain, &search, [1.0; 7]))
            .collect();
        let p = GaitSwitchingParams::default();
        let n = gs.len() as u32;
        let mut graph = GaitGraph {
            gaits: gs.iter().map(|g| g.name.clone()).collect(),
            edges: Vec::new(),
        };
        let mut direct = std::collections::BTreeMap::new();
        for a in 0..n {
            for b in (0..n).filter(|&b| b != a) {
                let r = execute_chain(
                    &model,
                    &terrain,
                    &gs,
                    &searchers,
                    &[a, b],
                    &p.switch_params(),
                );
                graph.edges.push((a, b, r.succeeded(p.confirm)));
                direct.insert((a, b), r);
            }
        }
        let ok = graph.edges.iter().filter(|e| e.2).count();
        assert!(ok > 0, "some direct switch succeeds: {graph:?}");
        // Each pair as if its direct switch had failed: the path the graph
        // then offers goes through another gait.
        let mut legs_run = 0;
        for &(a, b, _) in &graph.edges {
            let mut without = graph.clone();
            without.edges.retain(|e| (e.0, e.1) != (a, b));
            let Some(path) = without.path(a, b) else {
                continue;
            };
            assert_eq!((path[0], *path.last().unwrap()), (a, b));
            assert!(path.len() > 2);
            for e in path.windows(2) {
                assert_eq!(graph.direct(e[0], e[1]), Some(true), "{path:?}");
            }
            let r = execute_chain(&model, &terrain, &gs, &searchers, &path, &p.switch_params());
            // The first switch starts from the same state as the direct
            // edge's, so it is that edge's switch exactly; the later ones
            // start where the chain really is.
            assert_eq!(r.legs[0], direct[&(path[0], path[1])].legs[0]);
            let ends = replay(&model, &terrain, &gs, &r);
            let recorded: Vec<Walker> = r.legs.iter().map(|l| l.end).collect();
            assert_eq!(ends, recorded);
            legs_run += r.legs.len();
            // Success means every switch reached its target and executed
            // it `confirm` times; a failed chain stops at the failing leg.
            if r.succeeded(p.confirm) {
                assert_eq!(r.legs.len(), path.len() - 1);
                assert!(r.legs.iter().all(
                    |l| l.confirmed == p.confirm && *l.distances.last().unwrap() < p.tolerance
                ));
                assert_eq!(r.outcome(p.confirm, &graph.gaits), "switched");
            } else {
                assert!(!r.legs.last().unwrap().succeeded(p.confirm));
                assert!(
                    r.legs[..r.legs.len() - 1]
                        .iter()
                        .all(|l| l.succeeded(p.confirm))
                );
            }
        }
        assert!(legs_run > graph.edges.len(), "chains of two switches ran");
    }

    #[test]
    fn the_graph_finds_the_shortest_path_over_successful_switches_only() {
        let g = GaitGraph {
            gaits: (0..5).map(|i| format!("g{i}")).collect(),
            edges: vec![
                (0, 4, false),
                (0, 1, true),
                (1, 2, true),
                (2, 4, true),
                (1, 3, false),
                (0, 3, true),
                (3, 4, true),
            ],
        };
        assert_eq!(g.path(0, 4), Some(vec![0, 3, 4]));
        assert_eq!(g.path(1, 4), Some(vec![1, 2, 4]));
        assert_eq!(g.path(4, 0), None);
        assert_eq!(g.path(2, 2), Some(vec![2]));
        assert_eq!(g.direct(0, 4), Some(false));
        assert_eq!(g.direct(4, 0), None);
    }
}
