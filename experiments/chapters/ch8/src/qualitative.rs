//! Chapter 8's experiments: lifting gaits, then crossing fences of 2 to 20
//! mm (strong and weak pairs, without and with training, 5 mm closer and
//! further, transfer) and every other obstacle kind, by searching over
//! modified gaits.

use serde::{Deserialize, Serialize};

use model::base::check::Checker;
use model::base::rng::UnitRng;
use model::{BipedState, Model, ModelParams, Obstacle, ObstacleKind, Terrain, Walker};
use skills::codes::{CodeTable, Codes, EXAMPLE_GAIT, triplets};
use skills::control::{Plant, Track, run_controlled};
use skills::crossing::{
    CrossingParams, DepthStat, Evaluation, Execution, FAILURE_CLASSES, TieBreak, TrainingKeeps,
    Trial, TrialEnd, TrialStep, trial, usage,
};
use skills::exemplars::{EXEMPLARS_FILE, Exemplar, ExemplarLibrary, ExemplarStep};
use skills::gaits::Direction;
use skills::lift::{Base, Climb, LiftParams, Lifted, Pair, QualitativeArtifacts, climb, nearest};
use skills::modify::Modification;
use skills::search::{SearchParams, Searcher, walk, weights_for};
use skills::step_feedback::GaitfarmControlParams;
use stage::readout::{Animation, Departure};
use stage::{
    Artifacts, Document, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table,
    TypedStage, erase,
};

/// The experiment's parameters (`[qualitative]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct QualitativeParams {
    /// The search over gaits for foot height that makes the strong and
    /// weak pairs.
    pub lift: LiftParams,
    /// The crossing search (8.2).
    pub crossing: CrossingParams,
    /// Which gaits training keeps (8.2.2).
    pub training_keeps: TrainingKeeps,
    /// Fence heights tried, m (8.2: 2 to 20 mm).
    pub fence_heights_m: Vec<f64>,
    /// The obstacle's near edge ahead of the front foot at the start, m.
    pub gap_m: f64,
    /// "5 mm closer" and "5 mm further away" (8.2.2), m.
    pub shift_m: f64,
    /// Transfer (8.2.3): how the biped walks toward the obstacle before it
    /// crosses, for how many steps, and the search it falls back on where
    /// the controller cannot hold the gait.
    pub transfer_walk: TransferWalk,
    pub transfer_search: String,
    pub transfer_steps: u64,
    /// Every other obstacle kind: steps (m, negative: down), trenches
    /// (width, m) and slopes (gradients).
    pub step_heights_m: Vec<f64>,
    pub trench_width_m: f64,
    pub slope_gradients: Vec<f64>,
    /// The start of the thesis's example gait (8.1.2, figure 8.1): θ ψ φ η
    /// ζ as printed, read as degrees.
    pub example_start_deg: [f64; 5],
    /// Climb for lifting gaits from gait discovery's candidate steps too,
    /// not only from the named forward gaits.
    pub candidate_bases: bool,
}

impl Default for QualitativeParams {
    fn default() -> Self {
        QualitativeParams {
            lift: LiftParams::default(),
            crossing: CrossingParams::default(),
            training_keeps: TrainingKeeps::Executed,
            fence_heights_m: vec![
                0.002, 0.004, 0.006, 0.008, 0.01, 0.012, 0.014, 0.016, 0.018, 0.02,
            ],
            gap_m: 0.006,
            shift_m: 0.005,
            transfer_walk: TransferWalk::Controller,
            transfer_search: "gaitfarm".into(),
            transfer_steps: 3,
            step_heights_m: vec![0.01, -0.01],
            trench_width_m: 0.005,
            slope_gradients: vec![0.1, -0.1],
            example_start_deg: [-2.5, 5.0, -4.8, -0.2, -6.0],
            candidate_bases: true,
        }
    }
}

impl QualitativeParams {
    pub fn check(
        &self,
        c: &mut Checker,
        searches: &std::collections::BTreeMap<String, SearchParams>,
    ) {
        c.section("qualitative.lift", |c| self.lift.check(c));
        c.section("qualitative.crossing", |c| self.crossing.check(c));
        c.count("fence-heights-m", self.fence_heights_m.len() as u64, 1, 100);
        for (i, h) in self.fence_heights_m.iter().enumerate() {
            c.real(&format!("fence-heights-m[{i}]"), *h, 0.0, 0.1);
        }
        c.real("gap-m", self.gap_m, 0.0, 0.2);
        c.real("shift-m", self.shift_m, 0.0, 0.1);
        c.custom(
            "shift-m",
            self.gap_m - self.shift_m > 0.0,
            "must be less than gap-m: the closer start would stand on the obstacle",
        );
        c.custom(
            "transfer-search",
            searches.contains_key(&self.transfer_search),
            &format!("`{}` is not one of the searches", self.transfer_search),
        );
        c.count("transfer-steps", self.transfer_steps, 0, 100);
        for (i, h) in self.step_heights_m.iter().enumerate() {
            c.real(&format!("step-heights-m[{i}]"), *h, -0.1, 0.1);
        }
        c.real("trench-width-m", self.trench_width_m, 0.0, 0.1);
        for (i, g) in self.slope_gradients.iter().enumerate() {
            c.real(&format!("slope-gradients[{i}]"), *g, -1.0, 1.0);
        }
        for (i, a) in self.example_start_deg.iter().enumerate() {
            c.real(&format!("example-start-deg[{i}]"), *a, -90.0, 90.0);
        }
    }
}

/// How the transfer walk (8.2.3) steps toward the obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TransferWalk {
    /// gaitfarm's controller (`[gaitfarm-control]`, a departure: the
    /// thesis's chapter 7 controllers hold a named gait at most a few
    /// executions on this model) on
    /// the pair's first gait, for as many steps as it holds it; the
    /// `transfer-search` search for the rest.
    Controller,
    /// The `transfer-search` search for every step.
    Search,
}

impl TransferWalk {
    pub fn name(self) -> &'static str {
        match self {
            TransferWalk::Controller => "controller",
            TransferWalk::Search => "search",
        }
    }
}

/// What `qualitative` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: std::collections::BTreeMap<String, SearchParams>,
    pub qualitative: QualitativeParams,
    /// gaitfarm's controller, for the transfer walk.
    pub gaitfarm_control: GaitfarmControlParams,
}

const STRENGTHS: [&str; 2] = ["strong", "weak"];

fn bases_of(m: &Inputs, a: &Artifacts) -> Vec<Base> {
    let mut gaits: Vec<&skills::gaits::Gait> = Vec::new();
    if let Some(lib) = &a.gaits {
        gaits.extend(lib.gaits.iter());
    }
    if m.qualitative.candidate_bases
        && let Some(c) = &a.gait_candidates
    {
        gaits.extend(c.iter());
    }
    let mut out: Vec<Base> = Vec::new();
    for g in gaits {
        if g.direction != Direction::Forward {
            continue;
        }
        let neutral = m.searches.get(&g.search).and_then(|s| s.neutral_nm);
        let table = CodeTable::new(&m.model, neutral);
        let Some(codes) = table.codes(&g.recorded) else {
            continue;
        };
        if out.iter().any(|b| b.codes == codes && b.start == g.start) {
            continue;
        }
        out.push(Base {
            name: g.name.clone(),
            start: g.start,
            codes,
            table,
        });
    }
    out
}

// ---------------------------------------------------------------- lift

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LiftContext {
    model: ModelParams,
    params: QualitativeParams,
    bases: Vec<Base>,
    example_table: CodeTable,
}

#[derive(Debug)]
pub struct Lift;

impl TypedStage for Lift {
    type Context = LiftContext;
    type Output = Climb;
    type Inputs = Inputs;
    const KEY: StageKey = StageKey {
        experiment: "qualitative",
        stage: "lift",
    };
    fn prepare(m: &Inputs, a: &Artifacts) -> LiftContext {
        let neutral = m
            .searches
            .get(&m.qualitative.transfer_search)
            .and_then(|s| s.neutral_nm);
        LiftContext {
            model: m.model.crossing(),
            params: m.qualitative.clone(),
            bases: bases_of(m, a),
            example_table: CodeTable::new(&m.model, neutral),
        }
    }
    fn units(c: &LiftContext) -> u64 {
        c.bases.len() as u64
    }
    fn run_unit(c: &LiftContext, unit: u64, _: &mut UnitRng) -> Climb {
        let b = &c.bases[unit as usize];
        let model = Model::new(c.model);
        climb(
            &model,
            &Terrain::flat(),
            &b.table,
            &Walker::at_origin(b.start),
            (unit as usize, &b.codes),
            &c.params.lift,
        )
    }
    fn gather(c: &LiftContext, climbs: Vec<Climb>, a: &mut Artifacts, out: &mut StageOutput) {
        let mut t = Table::new(
            "qualitative-lift",
            &["base", "depth", "peak_clearance_mm", "pool"],
        );
        for (b, cl) in c.bases.iter().zip(&climbs) {
            for (d, p) in cl.path_peaks_m.iter().enumerate() {
                t.push(vec![
                    b.name.as_str().into(),
                    d.into(),
                    (1000.0 * p).into(),
                    cl.pool.len().into(),
                ]);
            }
        }
        out.tables.push(t);
        let pool: Vec<Lifted> = climbs
            .iter()
            .flat_map(|cl| cl.pool.iter().cloned())
            .collect();
        let targets = [c.params.lift.strong_m, c.params.lift.weak_m];
        let firsts: Vec<Option<(usize, Lifted)>> = targets
            .iter()
            .map(|&t| nearest(&pool, t).map(|l| (l.base, l.clone())))
            .collect();
        let highest = pool
            .iter()
            .map(|l| l.peak_m)
            .fold(f64::NEG_INFINITY, f64::max);
        let base_peak = climbs
            .iter()
            .filter_map(|cl| cl.path_peaks_m.first().copied())
            .fold(f64::NEG_INFINITY, f64::max);
        let base_peaks: Vec<String> = climbs
            .iter()
            .zip(&c.bases)
            .filter_map(|(cl, b)| {
                cl.path_peaks_m
                    .first()
                    .map(|p| format!("{} {:.1} mm", b.name, 1000.0 * p))
            })
            .take(2)
            .collect();
        let depths: Vec<usize> = climbs
            .iter()
            .filter(|cl| !cl.path_peaks_m.is_empty())
            .map(|cl| cl.path_peaks_m.len() - 1)
            .collect();
        let at_limit = depths
            .iter()
            .filter(|&&d| d as u64 >= c.params.lift.max_depth)
            .count();
        let deepest = depths.iter().copied().max().unwrap_or(0);
        let stops = if depths.is_empty() {
            String::new()
        } else if at_limit == 0 {
            format!(
                " Every climb stopped at a local maximum, where no modification lifts the foot \
                 higher: at depth {} to {} of the {} allowed (`lift.max-depth`).",
                depths.iter().copied().min().unwrap_or(0),
                deepest,
                c.params.lift.max_depth
            )
        } else {
            format!(
                " {} of {} climbs reached the depth limit ({}, `lift.max-depth`); the others \
                 stopped at a local maximum, where no modification lifts the foot higher.",
                at_limit,
                depths.len(),
                c.params.lift.max_depth
            )
        };
        out.notes.push(format!(
            "Lifting gaits: the climb over modified gaits started from {} forward base steps \
             (the named forward gaits and gait discovery's candidates whose recorded commands are \
             codes); as recorded they lift the swinging foot at most {:.1} mm (peak clearance; {}). \
             It evaluated {} executable gaits; the highest lifts the foot {:.1} mm. \
             `qualitative-lift.csv` gives the peak at each depth of each climb.{stops}",
            c.bases.len(),
            1000.0 * base_peak,
            base_peaks.join(", "),
            pool.len(),
            1000.0 * highest
        ));
        out.figures.extend(example_figures(c));
        a.qualitative = Some(QualitativeArtifacts {
            firsts,
            bases: c.bases.clone(),
            pairs: Vec::new(),
            exemplars: None,
        });
    }
}

/// The free foot from `start` under `codes` without an exchange, checked
/// slice by slice on flat ground (figures 8.1-8.5): points (x, z) in mm and
/// whether every command ran.
fn example_trace(
    model: &Model,
    table: &CodeTable,
    start: &Walker,
    codes: &[Codes],
) -> (Vec<(f64, f64)>, bool) {
    let flat = Terrain::flat();
    let mut w = *start;
    let f = w.free_foot(model);
    let mut pts = vec![(1000.0 * f[0], 1000.0 * f[2])];
    for &c in codes {
        match w.advance(model, &flat, table.command(c)) {
            Ok(n) => {
                w = n;
                let f = w.free_foot(model);
                pts.push((1000.0 * f[0], 1000.0 * f[2]));
            }
            Err(_) => return (pts, false),
        }
    }
    (pts, true)
}

fn example_figures(c: &LiftContext) -> Vec<Figure> {
    let model = Model::new(c.model);
    let q = c.params.example_start_deg.map(f64::to_radians);
    let start = Walker::at_origin(BipedState::at_rest(q));
    let g = EXAMPLE_GAIT.to_vec();
    let series = |label: String, codes: &[Codes], style| {
        let (pts, ok) = example_trace(&model, &c.example_table, &start, codes);
        Series {
            label: format!("{label}{}", if ok { "" } else { " (fails)" }),
            style,
            points: pts,
        }
    };
    let mut figs = vec![Figure {
        name: "qualitative-fig8-1-example".into(),
        title: format!(
            "Figure 8.1: the free foot under the example gait {} every 0.04 s",
            triplets(&g)
        ),
        x_label: "free foot x (mm)".into(),
        y_label: "free foot height (mm)".into(),
        series: vec![series("example gait".into(), &g, SeriesStyle::Points)],
    }];
    use Modification::*;
    let groups: [(&str, &str, Vec<Modification>); 4] = [
        (
            "8-2",
            "Figure 8.2: stronger and weaker torques at the hip (motor 2) and the leg's pitch (motor 1)",
            vec![Add(1), Sub(1), Add(0), Sub(0)],
        ),
        (
            "8-3",
            "Figure 8.3: the leg's roll (motor 3) softer and stronger; the leg's pitch amplified",
            vec![Add(2), Sub(2), AmplifyUp(0), AmplifyDown(0)],
        ),
        (
            "8-4",
            "Figure 8.4: the leg's and the hip's roll amplified (motors 3 and 2)",
            vec![AmplifyUp(2), AmplifyDown(2), AmplifyUp(1), AmplifyDown(1)],
        ),
        (
            "8-5",
            "Figure 8.5: adding and removing motor commands",
            vec![Lengthen, Shorten],
        ),
    ];
    for (n, title, mods) in groups {
        let mut s = vec![series("original".into(), &g, SeriesStyle::Points)];
        for m in mods {
            if let Some(mg) = m.apply(&g, 12) {
                s.push(series(m.name(), &mg, SeriesStyle::Points));
            }
        }
        figs.push(Figure {
            name: format!("qualitative-fig{n}-modifications"),
            title: title.into(),
            x_label: "free foot x (mm)".into(),
            y_label: "free foot height (mm)".into(),
            series: s,
        });
    }
    figs
}

// ---------------------------------------------------------------- pairs

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PairsContext {
    model: ModelParams,
    params: QualitativeParams,
    bases: Vec<Base>,
    firsts: Vec<Option<(usize, Lifted)>>,
}

#[derive(Debug)]
pub struct Pairs;

impl TypedStage for Pairs {
    type Context = PairsContext;
    type Output = Option<Lifted>;
    type Inputs = Inputs;
    const KEY: StageKey = StageKey {
        experiment: "qualitative",
        stage: "pairs",
    };
    fn prepare(m: &Inputs, a: &Artifacts) -> PairsContext {
        let q = a.qualitative.as_ref().expect("qualitative/lift runs first");
        PairsContext {
            model: m.model.crossing(),
            params: m.qualitative.clone(),
            bases: q.bases.clone(),
            firsts: q.firsts.clone(),
        }
    }
    fn units(c: &PairsContext) -> u64 {
        c.firsts.len() as u64
    }
    fn run_unit(c: &PairsContext, unit: u64, _: &mut UnitRng) -> Option<Lifted> {
        let (bi, first) = c.firsts[unit as usize].as_ref()?;
        let table = &c.bases[*bi].table;
        let model = Model::new(c.model);
        let flat = Terrain::flat();
        let mut pool = Vec::new();
        let n = c.bases.len();
        let mut from: Vec<(usize, &[Codes])> = vec![(n, &first.codes)];
        from.extend(
            c.bases
                .iter()
                .enumerate()
                .map(|(i, b)| (i, b.codes.as_slice())),
        );
        for (i, codes) in from {
            let cl = climb(&model, &flat, table, &first.end, (i, codes), &c.params.lift);
            pool.extend(cl.pool);
        }
        let target = [c.params.lift.strong_m, c.params.lift.weak_m][unit as usize];
        nearest(&pool, target).cloned()
    }
    fn gather(
        c: &PairsContext,
        seconds: Vec<Option<Lifted>>,
        a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let mut t = Table::new(
            "qualitative-gaits",
            &[
                "pair",
                "leg",
                "gait",
                "slices",
                "peak_clearance_mm",
                "lowest_clearance_mm",
                "step_mm",
                "depth",
                "base",
                "modifications",
            ],
        );
        let mut pairs = Vec::new();
        let n = c.bases.len();
        for (k, second) in seconds.into_iter().enumerate() {
            let first = c.firsts[k].as_ref();
            for (leg, l) in [("first", first.map(|f| &f.1)), ("second", second.as_ref())] {
                let Some(l) = l else { continue };
                let base = if l.base == n {
                    "the first gait".to_string()
                } else {
                    c.bases[l.base].name.clone()
                };
                t.push(vec![
                    STRENGTHS[k].into(),
                    leg.into(),
                    triplets(&l.codes).into(),
                    l.codes.len().into(),
                    (1000.0 * l.peak_m).into(),
                    (1000.0 * l.low_m).into(),
                    (1000.0 * l.step_m).into(),
                    l.path.len().into(),
                    base.into(),
                    l.path
                        .iter()
                        .map(|m| m.name())
                        .collect::<Vec<_>>()
                        .join(" ")
                        .into(),
                ]);
            }
            pairs.push(match (first, second) {
                (Some((bi, f)), Some(s)) => {
                    let base_of = |l: &Lifted| {
                        if l.base == n {
                            "the first gait".to_string()
                        } else {
                            format!("`{}`", c.bases[l.base].name)
                        }
                    };
                    let target = 1000.0 * [c.params.lift.strong_m, c.params.lift.weak_m][k];
                    out.notes.push(format!(
                        "The {} pair (thesis: its gaits lift the foot about {:.0} mm, 8.2.1; here \
                         {:.1} mm and {:.1} mm): the first gait {} lifts the swinging foot {:.1} mm \
                         ({:+.1} mm from the thesis's {:.0} mm) and steps {:.1} mm, climbed from {} \
                         at depth {}; the second {} (from where the first ends) lifts it {:.1} mm \
                         ({:+.1} mm) and steps {:.1} mm, climbed from {} at depth {}. Neither lets \
                         the foot below {:.1} mm.",
                        STRENGTHS[k],
                        target,
                        1000.0 * f.peak_m,
                        1000.0 * s.peak_m,
                        triplets(&f.codes),
                        1000.0 * f.peak_m,
                        1000.0 * f.peak_m - target,
                        target,
                        1000.0 * f.step_m,
                        base_of(f),
                        f.path.len(),
                        triplets(&s.codes),
                        1000.0 * s.peak_m,
                        1000.0 * s.peak_m - target,
                        1000.0 * s.step_m,
                        base_of(&s),
                        s.path.len(),
                        1000.0 * f.low_m.min(s.low_m),
                    ));
                    for (leg, l) in [("first", f), ("second", &s)] {
                        out.departures.push(Departure::new(
                            "qualitative",
                            format!("{}_pair.{leg}_peak_clearance_mm", STRENGTHS[k]),
                            "gaitfarm's climb over modified gaits for foot height".into(),
                            1000.0 * l.peak_m,
                        ));
                    }
                    Some(Pair {
                        strength: STRENGTHS[k].into(),
                        base: c.bases[*bi].name.clone(),
                        start: c.bases[*bi].start,
                        table: c.bases[*bi].table,
                        first: f.clone(),
                        second: s,
                    })
                }
                _ => {
                    out.notes.push(format!(
                        "No {} pair: the climb found no executable lifting gait for both legs.",
                        STRENGTHS[k]
                    ));
                    None
                }
            });
        }
        out.tables.push(t);
        out.tables.push(code_table(&pairs));
        if let Some(note) = code_note(&pairs) {
            out.notes.push(note);
        }
        a.qualitative.get_or_insert_with(Default::default).pairs = pairs;
    }
}

/// Every code 0-9 and its torque on each motor, N m, as each pair's
/// gaits translate them (8.1.2).
fn code_table(pairs: &[Option<Pair>]) -> Table {
    let mut t = Table::new(
        "qualitative-codes",
        &["pair", "code", "u1_nm", "u2_nm", "u3_nm"],
    );
    for p in pairs.iter().flatten() {
        for code in 0..=skills::codes::MAX_CODE {
            let u = p.table.command([code; 3]).u;
            t.push(vec![
                p.strength.as_str().into(),
                u64::from(code).into(),
                u[0].into(),
                u[1].into(),
                u[2].into(),
            ]);
        }
    }
    t
}

/// The code-to-torque mapping in words, from the pairs' tables.
fn code_note(pairs: &[Option<Pair>]) -> Option<String> {
    let all: Vec<&Pair> = pairs.iter().flatten().collect();
    let same = all.windows(2).all(|w| w[0].table == w[1].table);
    let shown: Vec<&Pair> = if same {
        all.iter().take(1).copied().collect()
    } else {
        all.clone()
    };
    let parts: Vec<String> = shown
        .iter()
        .map(|p| {
            let t = &p.table;
            let row = |m: usize| {
                format!(
                    "u{} {:.3} to {:.3} N m in steps of {:.3}",
                    m + 1,
                    t.torque(m, 0),
                    t.torque(m, skills::codes::MAX_CODE),
                    t.per_code_nm[m]
                )
            };
            format!(
                "{} code {} is the neutral torque ({:.3}, {:.3}, {:.3} N m) of the search that \
                 found its base; {}, {}, {}",
                if same && all.len() > 1 {
                    "for both pairs".to_string()
                } else {
                    format!("for the {} pair", p.strength)
                },
                t.neutral_code,
                t.neutral_nm[0],
                t.neutral_nm[1],
                t.neutral_nm[2],
                row(0),
                row(1),
                row(2)
            )
        })
        .collect();
    (!parts.is_empty()).then(|| {
        format!(
            "Torque codes (8.1.2, `model.codes`): {}. `qualitative-codes.csv` lists every code 0-9.",
            parts.join("; ")
        )
    })
}

// ---------------------------------------------------------------- cross

/// One obstacle of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleSpec {
    pub kind: ObstacleKind,
    /// Fence or step height (m), slope gradient; not read for trenches.
    pub height: f64,
    pub width: f64,
    /// e.g. `fence 8 mm`.
    pub label: String,
    /// The fence height in mm for the metric (fences only).
    pub height_mm: f64,
}

/// One experiment of chapter 8: a pair, training or not, where it starts,
/// and the obstacles it tries in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub name: String,
    pub pair: usize,
    pub training: bool,
    pub gap_m: f64,
    pub transfer: bool,
    pub obstacles: Vec<ObstacleSpec>,
    /// The thesis's figure it reproduces, e.g. `8.8`.
    pub figure: String,
}

/// The cases with a `qualitative/*` metric: (case, metric key).
pub const METRIC_CASES: [(&str, &str); 8] = [
    ("strong-no-training", "strong_no_training"),
    ("strong-training", "strong_training"),
    ("weak-no-training", "weak_no_training"),
    ("weak-closer-5mm", "weak_closer_5mm"),
    ("weak-further-5mm", "weak_further_5mm"),
    ("strong-further-5mm", "strong_further_5mm"),
    ("strong-transfer", "strong_transfer"),
    ("weak-transfer", "weak_transfer"),
];

fn cases(p: &QualitativeParams) -> Vec<Case> {
    let fences: Vec<ObstacleSpec> = p
        .fence_heights_m
        .iter()
        .map(|&h| ObstacleSpec {
            kind: ObstacleKind::Wall,
            height: h,
            width: 0.0,
            label: format!("fence {} mm", fmt_mm(h)),
            height_mm: (1e6 * h).round() / 1e3,
        })
        .collect();
    let mut kinds: Vec<ObstacleSpec> = p
        .step_heights_m
        .iter()
        .map(|&h| ObstacleSpec {
            kind: ObstacleKind::Step,
            height: h,
            width: 1.0,
            label: format!(
                "step {} mm {}",
                fmt_mm(h.abs()),
                if h >= 0.0 { "up" } else { "down" }
            ),
            height_mm: f64::NAN,
        })
        .collect();
    kinds.push(ObstacleSpec {
        kind: ObstacleKind::Ditch,
        height: 0.0,
        width: p.trench_width_m,
        label: format!("trench {} mm", fmt_mm(p.trench_width_m)),
        height_mm: f64::NAN,
    });
    kinds.extend(p.slope_gradients.iter().map(|&g| ObstacleSpec {
        kind: ObstacleKind::Slope,
        height: g,
        width: 0.0,
        label: format!("slope {g}"),
        height_mm: f64::NAN,
    }));
    let case = |name: &str,
                pair,
                training,
                gap_m,
                transfer,
                obstacles: &Vec<ObstacleSpec>,
                figure: &str| Case {
        name: name.into(),
        pair,
        training,
        gap_m,
        transfer,
        obstacles: obstacles.clone(),
        figure: figure.into(),
    };
    let (g, s) = (p.gap_m, p.shift_m);
    vec![
        case("strong-no-training", 0, false, g, false, &fences, "8.8"),
        case("weak-no-training", 1, false, g, false, &fences, "8.9"),
        case("strong-training", 0, true, g, false, &fences, "8.10"),
        case("weak-training", 1, true, g, false, &fences, "8.11"),
        case("weak-closer-5mm", 1, true, g - s, false, &fences, "8.12"),
        case(
            "weak-further-5mm",
            1,
            true,
            g + s,
            false,
            &fences,
            "8.13-8.14",
        ),
        case("strong-closer-5mm", 0, true, g - s, false, &fences, ""),
        case("strong-further-5mm", 0, true, g + s, false, &fences, ""),
        case("strong-transfer", 0, true, g, true, &fences, "8.16"),
        case("weak-transfer", 1, true, g, true, &fences, "8.17"),
        case("strong-obstacles", 0, false, g, false, &kinds, ""),
        case("weak-obstacles", 1, false, g, false, &kinds, ""),
    ]
}

fn fmt_mm(m: f64) -> String {
    format!("{}", (1e6 * m).round() / 1e3)
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CrossContext {
    model: ModelParams,
    params: QualitativeParams,
    pairs: Vec<Option<Pair>>,
    cases: Vec<Case>,
    /// (case, obstacle): one obstacle, or all of a training case's in order.
    units: Vec<(usize, Option<usize>)>,
    transfer_search: SearchParams,
    transfer_weights: [f64; 7],
    control: GaitfarmControlParams,
    /// The code table of the thesis's example gait (figures 8.1, 8.6-8.7).
    example_table: CodeTable,
}

/// One obstacle tried.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    pub obstacle: usize,
    pub terrain: Terrain,
    pub beyond_x: f64,
    pub trial: Trial,
    /// Repertoire size when the attempt started.
    pub repertoire: u64,
}

/// A unit's output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossOutput {
    /// Transfer: the step ends of the walk toward the obstacle, and what
    /// walked each step.
    pub approach: Vec<Walker>,
    pub approach_by: Vec<TransferWalk>,
    /// Transfer with the controller: why it stopped before
    /// `transfer-steps`, when it did.
    pub controller_stop: Option<String>,
    pub attempts: Vec<Attempt>,
}

/// The walk toward the obstacle (8.2.3): up to `steps` executions of the
/// pair's first gait under gaitfarm's controller (with `walk` =
/// controller), then the search for the steps left. Returns the step ends,
/// what walked each, and why the controller stopped early.
#[allow(clippy::too_many_arguments)]
pub fn approach(
    model: &Model,
    pair: &Pair,
    how: TransferWalk,
    control: &GaitfarmControlParams,
    search: &SearchParams,
    weights: [f64; 7],
    start: Walker,
    steps: u64,
) -> (Vec<Walker>, Vec<TransferWalk>, Option<String>) {
    let flat = Terrain::flat();
    let mut ends = Vec::new();
    let mut stop = None;
    if how == TransferWalk::Controller {
        let gait = pair.first_gait();
        match skills::control::gaitfarm(model, &gait, control) {
            Ok((ctl, _)) => {
                let track = Track::of(model, &gait);
                // One run per length, so that each step end is the end of a
                // run with the controller's memory carried through.
                for k in 1..=steps {
                    let r = run_controlled(
                        model,
                        &flat,
                        &track,
                        Some(&ctl),
                        &Plant::default(),
                        start,
                        k,
                        false,
                    );
                    if r.repeats < k {
                        stop = Some(format!(
                            "gaitfarm's controller failed in execution {k} of the first gait ({})",
                            r.failure.map_or("none".into(), |f| f.name())
                        ));
                        break;
                    }
                    ends.push(r.end);
                }
            }
            Err(e) => stop = Some(format!("gaitfarm's controller has no design: {e}")),
        }
    }
    let mut by = vec![TransferWalk::Controller; ends.len()];
    let here = ends.last().copied().unwrap_or(start);
    let rest = steps - ends.len() as u64;
    if rest > 0 {
        let s = Searcher::new(model, &flat, search, weights, &here);
        let w = walk(&s, here, rest);
        ends.extend(w.steps.iter().map(|s| s.end));
        by.resize(ends.len(), TransferWalk::Search);
    }
    (ends, by, stop)
}

#[derive(Debug)]
pub struct Cross;

/// Places obstacle `o` `gap_m` ahead of the front foot of `start`.
pub fn place(model: &Model, start: &Walker, o: &ObstacleSpec, gap_m: f64) -> (Terrain, f64) {
    let front = start.foot[0].max(start.free_foot(model)[0]);
    let x = front + gap_m;
    let ob = Obstacle {
        kind: o.kind,
        x,
        height: o.height,
        width: o.width,
    };
    let beyond = ob.beyond_x();
    (
        Terrain {
            obstacles: vec![ob],
        },
        beyond,
    )
}

impl TypedStage for Cross {
    type Context = CrossContext;
    type Output = CrossOutput;
    type Inputs = Inputs;
    const KEY: StageKey = StageKey {
        experiment: "qualitative",
        stage: "cross",
    };
    fn prepare(m: &Inputs, a: &Artifacts) -> CrossContext {
        let q = a
            .qualitative
            .as_ref()
            .expect("qualitative/pairs runs first");
        let cases = cases(&m.qualitative);
        let mut units = Vec::new();
        for (i, c) in cases.iter().enumerate() {
            if q.pairs.get(c.pair).is_none_or(|p| p.is_none()) {
                continue;
            }
            if c.training {
                units.push((i, None));
            } else {
                units.extend((0..c.obstacles.len()).map(|k| (i, Some(k))));
            }
        }
        let ts = m.searches[&m.qualitative.transfer_search].clone();
        let survival = a.weights.as_ref().map_or([1.0; 7], |w| w.inner7());
        CrossContext {
            control: m.gaitfarm_control.clone(),
            example_table: CodeTable::new(&m.model, ts.neutral_nm),
            model: m.model.crossing(),
            params: m.qualitative.clone(),
            pairs: q.pairs.clone(),
            cases,
            units,
            transfer_weights: weights_for(&ts.weights, survival),
            transfer_search: ts,
        }
    }
    fn units(c: &CrossContext) -> u64 {
        c.units.len() as u64
    }
    fn run_unit(c: &CrossContext, unit: u64, _: &mut UnitRng) -> CrossOutput {
        let (ci, which) = c.units[unit as usize];
        let case = &c.cases[ci];
        let pair = c.pairs[case.pair]
            .as_ref()
            .expect("units only for pairs that exist");
        let model = Model::new(c.model);
        let mut start = Walker::at_origin(pair.start);
        let (mut approach_ends, mut approach_by, mut controller_stop) =
            (Vec::new(), Vec::new(), None);
        if case.transfer {
            (approach_ends, approach_by, controller_stop) = approach(
                &model,
                pair,
                c.params.transfer_walk,
                &c.control,
                &c.transfer_search,
                c.transfer_weights,
                start,
                c.params.transfer_steps,
            );
            if let Some(last) = approach_ends.last() {
                start = *last;
            }
        }
        let mut repertoire = vec![pair.first.codes.clone(), pair.second.codes.clone()];
        let train = case.training.then_some(c.params.training_keeps);
        let obstacles: Vec<usize> = match which {
            Some(k) => vec![k],
            None => (0..case.obstacles.len()).collect(),
        };
        let attempts = obstacles
            .into_iter()
            .map(|k| {
                let (terrain, beyond_x) = place(&model, &start, &case.obstacles[k], case.gap_m);
                let size = repertoire.len() as u64;
                let trial = trial(
                    &model,
                    &terrain,
                    &pair.table,
                    &mut repertoire,
                    start,
                    beyond_x,
                    &c.params.crossing,
                    train,
                );
                Attempt {
                    obstacle: k,
                    terrain,
                    beyond_x,
                    trial,
                    repertoire: size,
                }
            })
            .collect();
        CrossOutput {
            approach: approach_ends,
            approach_by,
            controller_stop,
            attempts,
        }
    }
    fn gather(
        c: &CrossContext,
        outputs: Vec<CrossOutput>,
        a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        gather_cross(c, outputs, a, out);
    }
}

fn mods(path: &[Modification]) -> String {
    path.iter().map(|m| m.name()).collect::<Vec<_>>().join(" ")
}

/// Highest fence crossed with both legs, and with at least one, mm (0: none).
fn highest(case: &Case, attempts: &[&Attempt]) -> (f64, f64) {
    let mut both: f64 = 0.0;
    let mut one: f64 = 0.0;
    for at in attempts {
        let h = case.obstacles[at.obstacle].height_mm;
        if !h.is_finite() {
            continue;
        }
        if at.trial.end == TrialEnd::Crossed {
            both = both.max(h);
        }
        if at.trial.most_feet_across >= 1 {
            one = one.max(h);
        }
    }
    (both, one)
}

fn gather_cross(
    c: &CrossContext,
    outputs: Vec<CrossOutput>,
    a: &mut Artifacts,
    out: &mut StageOutput,
) {
    let model = Model::new(c.model);
    // Attempts per case, in obstacle order.
    let mut by_case: Vec<Vec<&Attempt>> = vec![Vec::new(); c.cases.len()];
    let mut approach: Vec<Option<&CrossOutput>> = vec![None; c.cases.len()];
    for (o, &(ci, _)) in outputs.iter().zip(&c.units) {
        by_case[ci].extend(o.attempts.iter());
        if c.cases[ci].transfer && approach[ci].is_none() {
            approach[ci] = Some(o);
        }
    }
    let mut transfer_t = Table::new(
        "qualitative-transfer",
        &[
            "case",
            "step",
            "walked_with",
            "support_foot_x_mm",
            "free_foot_x_mm",
            "free_foot_height_mm",
        ],
    );
    for (case, o) in c.cases.iter().zip(&approach) {
        let Some(o) = o else { continue };
        for (k, (w, by)) in o.approach.iter().zip(&o.approach_by).enumerate() {
            let f = w.free_foot(&model);
            transfer_t.push(vec![
                case.name.as_str().into(),
                (k + 1).into(),
                by.name().into(),
                (1000.0 * w.foot[0]).into(),
                (1000.0 * f[0]).into(),
                (1000.0 * f[2]).into(),
            ]);
        }
    }
    let mut trials = Table::new(
        "qualitative",
        &[
            "case",
            "pair",
            "training",
            "gap_mm",
            "transfer",
            "obstacle",
            "height_mm",
            "most_feet_across",
            "crossed",
            "end",
            "steps",
            "nodes",
            "repertoire",
        ],
    );
    let mut steps_t = Table::new(
        "qualitative-steps",
        &[
            "case",
            "obstacle",
            "step",
            "gait",
            "origin",
            "modifications",
            "depth",
            "displacement_mm",
            "peak_clearance_mm",
            "lowest_clearance_mm",
            "feet_across",
            "nodes",
        ],
    );
    let mut depths_t = Table::new(
        "qualitative-depths",
        &[
            "case",
            "obstacle",
            "search",
            "depth",
            "nodes",
            "executable",
            "best_displacement_mm",
            "peak_clearance_mm",
            "hit_obstacle",
            "fell",
            "sank",
            "no_exchange",
        ],
    );
    let mut summary = Table::new(
        "qualitative-summary",
        &[
            "case",
            "highest_both_legs_mm",
            "highest_one_leg_mm",
            "crossings",
            "attempts",
            "nodes",
            "thesis_mm",
        ],
    );
    let mut use_all = [0u64; 14];
    let mut use_crossed = [0u64; 14];
    let mut exemplars = Vec::new();
    let mut total_nodes = 0u64;
    for (ci, case) in c.cases.iter().enumerate() {
        let pair = c.pairs[case.pair].as_ref();
        let atts = &by_case[ci];
        if atts.is_empty() {
            continue;
        }
        let mut case_nodes = 0;
        for at in atts {
            let o = &case.obstacles[at.obstacle];
            let tr = &at.trial;
            let nodes: u64 = tr
                .steps
                .iter()
                .flat_map(|s| &s.depths)
                .map(|d| u64::from(d.nodes))
                .sum::<u64>()
                + tr.failed_search
                    .iter()
                    .flatten()
                    .map(|d| u64::from(d.nodes))
                    .sum::<u64>();
            case_nodes += nodes;
            trials.push(vec![
                case.name.as_str().into(),
                STRENGTHS[case.pair].into(),
                u64::from(case.training).into(),
                (1000.0 * case.gap_m).into(),
                u64::from(case.transfer).into(),
                o.label.as_str().into(),
                o.height_mm.into(),
                u64::from(tr.most_feet_across).into(),
                u64::from(tr.end == TrialEnd::Crossed).into(),
                tr.end.name().into(),
                tr.steps.len().into(),
                nodes.into(),
                at.repertoire.into(),
            ]);
            let u = usage(tr);
            for i in 0..14 {
                use_all[i] += u[i];
                if tr.end == TrialEnd::Crossed {
                    use_crossed[i] += u[i];
                }
            }
            let depth_rows = |search: String, ds: &[DepthStat], t: &mut Table| {
                for d in ds {
                    t.push(vec![
                        case.name.as_str().into(),
                        o.label.as_str().into(),
                        search.as_str().into(),
                        u64::from(d.depth).into(),
                        u64::from(d.nodes).into(),
                        u64::from(d.executable).into(),
                        (1000.0 * d.best_value_m).into(),
                        (1000.0 * d.peak_m).into(),
                        u64::from(d.failures[0]).into(),
                        u64::from(d.failures[1]).into(),
                        u64::from(d.failures[2]).into(),
                        u64::from(d.failures[3]).into(),
                    ]);
                }
            };
            for (k, s) in tr.steps.iter().enumerate() {
                let e: &Execution = &s.execution;
                steps_t.push(vec![
                    case.name.as_str().into(),
                    o.label.as_str().into(),
                    (k + 1).into(),
                    triplets(&s.candidate.codes).into(),
                    s.candidate.origin.into(),
                    mods(&s.candidate.path).into(),
                    s.candidate.path.len().into(),
                    (1000.0 * e.value).into(),
                    (1000.0 * e.peak_m).into(),
                    (1000.0 * e.low_m).into(),
                    u64::from(s.feet_across).into(),
                    s.depths
                        .iter()
                        .map(|d| u64::from(d.nodes))
                        .sum::<u64>()
                        .into(),
                ]);
                depth_rows(format!("step {}", k + 1), &s.depths, &mut depths_t);
            }
            if let Some(ds) = &tr.failed_search {
                depth_rows("failed".into(), ds, &mut depths_t);
            }
            if tr.end == TrialEnd::Crossed
                && let Some(p) = pair
            {
                exemplars.push(Exemplar {
                    name: format!("{}/{}", case.name, o.label.replace(' ', "-")),
                    case: case.name.clone(),
                    obstacle: o.label.clone(),
                    terrain: at.terrain.clone(),
                    beyond_x_m: at.beyond_x,
                    start: tr.start,
                    steps: tr
                        .steps
                        .iter()
                        .map(|s| ExemplarStep {
                            gait: triplets(&s.candidate.codes),
                            origin: s.candidate.origin as u64,
                            modifications: s.candidate.path.iter().map(|m| m.name()).collect(),
                            commands: p
                                .table
                                .commands(&s.candidate.codes)
                                .iter()
                                .map(|u| u.u)
                                .collect(),
                            states: s.execution.trace.clone(),
                        })
                        .collect(),
                });
            }
        }
        total_nodes += case_nodes;
        let (both, one) = highest(case, atts);
        let crossings = atts
            .iter()
            .filter(|a| a.trial.end == TrialEnd::Crossed)
            .count();
        let metric = METRIC_CASES
            .iter()
            .find(|(n, _)| *n == case.name)
            .map(|(_, k)| *k);
        let thesis = metric.map(|k| stage::thesis::value("qualitative", k));
        summary.push(vec![
            case.name.as_str().into(),
            both.into(),
            one.into(),
            crossings.into(),
            atts.len().into(),
            case_nodes.into(),
            thesis.map_or(String::new(), |t| t.to_string()).into(),
        ]);
        if let Some(k) = metric {
            out.metrics
                .push(stage::thesis::metric("qualitative", k, both));
        }
        out.notes.push(case_note(
            &model,
            case,
            atts,
            both,
            one,
            thesis,
            approach[ci],
            &c.params,
        ));
        if atts
            .iter()
            .any(|a| case.obstacles[a.obstacle].height_mm.is_finite())
        {
            out.departures.push(Departure::new(
                "qualitative",
                format!("{}.highest_one_leg_mm", case.name),
                "chapter 8's crossing search, at least one leg across".into(),
                one,
            ));
        }
        // The highest crossing (or, for the other obstacle kinds, the first
        // one) as an animation.
        if let Some(at) = atts
            .iter()
            .filter(|a| a.trial.end == TrialEnd::Crossed)
            .max_by(|a, b| {
                let h = |x: &Attempt| case.obstacles[x.obstacle].height_mm;
                h(a).total_cmp(&h(b)).then(b.obstacle.cmp(&a.obstacle))
            })
        {
            let mut frames = vec![at.trial.start];
            for s in &at.trial.steps {
                frames.extend(s.execution.trace.iter().copied());
            }
            let label = &case.obstacles[at.obstacle].label;
            out.animations.push(Animation::of_walk(
                &model,
                &at.terrain,
                format!("qualitative-{}-{}", case.name, label.replace(' ', "-")),
                format!("`{}` crosses the {label} with modified gaits", case.name),
                &frames,
            ));
        }
        if !case.figure.is_empty() || case.name.ends_with("obstacles") {
            out.figures.extend(case_figures(&model, case, atts));
        }
        if case.transfer
            && case.name.starts_with("strong")
            && let (Some(ap), Some(first)) = (approach[ci], atts.first())
        {
            out.figures.push(transfer_figure(&model, case, ap, first));
        }
    }
    let (fig, note) = example_crossing(c, &model);
    out.figures.push(fig);
    out.notes.push(note);
    if let Some((ci, at)) = c.cases.iter().enumerate().find_map(|(ci, case)| {
        (case.name == "strong-no-training")
            .then(|| {
                by_case[ci]
                    .iter()
                    .find(|a| a.trial.end == TrialEnd::Crossed)
                    .map(|a| (ci, *a))
            })
            .flatten()
    }) {
        out.figures
            .push(single_crossing_figure(&model, &c.cases[ci], at));
    }
    let mut usage_t = Table::new(
        "qualitative-usage",
        &["modification", "uses", "uses_in_crossings"],
    );
    for (i, m) in Modification::ALL.iter().enumerate() {
        usage_t.push(vec![
            m.name().into(),
            use_all[i].into(),
            use_crossed[i].into(),
        ]);
    }
    let used = use_all.iter().filter(|&&u| u > 0).count();
    let used_x = use_crossed.iter().filter(|&&u| u > 0).count();
    let mut order: Vec<usize> = (0..14).collect();
    order.sort_by(|&i, &j| use_all[j].cmp(&use_all[i]).then(i.cmp(&j)));
    out.notes.push(format!(
        "Modification usage: the executed gaits used {used} of the 14 modifications ({used_x} in \
         crossings that succeeded); the thesis: 4 of its 16. Most used: {}. The searches evaluated \
         {total_nodes} gaits in all (`qualitative-usage.csv`).",
        order
            .iter()
            .take(4)
            .filter(|&&i| use_all[i] > 0)
            .map(|&i| format!("{} ({})", Modification::ALL[i].name(), use_all[i]))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    out.notes.push(format!(
        "{} successful crossings are written to `{EXEMPLARS_FILE}` as chapter 9's exemplars \
         (`gaitfarm exemplars show DIR` lists them).",
        exemplars.len()
    ));
    let p = &c.params;
    out.notes.push(format!(
        "Readings of what chapter 8 leaves unprinted, each a named option or stated rule: the \
         code-to-torque mapping is `model.codes` (see the model of record); a gait of odd length \
         n is amplified with its first ⌊n/2⌋ slices as the first half; `lengthen` appends each \
         motor's mean code rounded half away from zero; the evaluation (\"displacement toward and \
         across\") is `crossing.evaluation = \"{}\"`: {}, to the end of the step or to the last \
         slice before a failure; ties in the hill climb are `crossing.tie-break = \"{}\"`: {}, and \
         no gait is evaluated twice in one search; a search gives up after depth {} \
         (`crossing.max-depth`), a crossing after {} executed gaits (`crossing.max-steps`, the \
         step limit); crossed is `crossing.crossed = \"{}\"`: a foot is across when it stands \
         beyond a fence's or trench's far edge or a step's or slope's near edge at a step end, and \
         an obstacle is crossed when both feet are; the obstacle's near edge is {} mm ahead of the \
         front foot (`gap-m`), closer and further by {} mm; training keeps `{}` gaits; transfer \
         walks {} steps toward the fence with {} (`transfer-walk = \"{}\"`); a modified gait has \
         at most {} slices; the free foot may sink {} mm (the crossing limit).",
        p.crossing.evaluation.name(),
        match p.crossing.evaluation {
            Evaluation::SwingFootForward => "the swinging foot's forward displacement",
            Evaluation::HipForward => "the hip's forward displacement",
        },
        p.crossing.tie_break.name(),
        match p.crossing.tie_break {
            TieBreak::FirstGenerated =>
                "the gait generated first wins (repertoire order, then add, sub, shorten, \
                 lengthen, amplify-up, amplify-down, motors 1-3)",
            TieBreak::LastGenerated => "the gait generated last wins",
        },
        p.crossing.max_depth,
        p.crossing.max_steps,
        p.crossing.crossed.name(),
        fmt_mm(p.gap_m),
        fmt_mm(p.shift_m),
        match p.training_keeps {
            TrainingKeeps::Executed => "executed",
            TrainingKeeps::Crossings => "crossings",
        },
        p.transfer_steps,
        match p.transfer_walk {
            TransferWalk::Controller => format!(
                "gaitfarm's controller on the pair's first gait (a departure), the `{}` search \
                 where it cannot hold the gait",
                p.transfer_search
            ),
            TransferWalk::Search => format!("the `{}` search", p.transfer_search),
        },
        p.transfer_walk.name(),
        p.crossing.max_slices,
        fmt_mm(c.model.contact.max_sink_m),
    ));
    out.tables
        .extend([summary, trials, steps_t, depths_t, usage_t, transfer_t]);
    let lib = ExemplarLibrary::new(c.model.dt_s, exemplars);
    out.documents.push(Document {
        name: EXEMPLARS_FILE.into(),
        text: lib.to_toml(),
    });
    a.qualitative.get_or_insert_with(Default::default).exemplars = Some(lib);
}

#[allow(clippy::too_many_arguments)]
fn case_note(
    model: &Model,
    case: &Case,
    atts: &[&Attempt],
    both: f64,
    one: f64,
    thesis: Option<stage::thesis::ThesisValue>,
    approach: Option<&CrossOutput>,
    p: &QualitativeParams,
) -> String {
    let transfer = match (case.transfer, approach) {
        (true, Some(o)) => {
            let by = |k: TransferWalk| o.approach_by.iter().filter(|&&b| b == k).count();
            format!(
                ", after walking {} of {} steps toward it: {} with gaitfarm's controller on the \
                 pair's first gait (a departure: the thesis walks with its chapter 7 gait \
                 controller; on this model those hold a named gait at most 6 executions, see \
                 `gaitfarm-control-hold.csv`){}, {} with \
                 the `{}` search; the start was reached {}",
                o.approach.len(),
                p.transfer_steps,
                by(TransferWalk::Controller),
                o.controller_stop
                    .as_ref()
                    .map_or(String::new(), |s| format!(" ({s})")),
                by(TransferWalk::Search),
                p.transfer_search,
                match o.approach_by.last() {
                    Some(TransferWalk::Controller) => "by the controller",
                    Some(TransferWalk::Search) => "by the search",
                    None => "by neither: it is the pair's own start",
                }
            )
        }
        _ => String::new(),
    };
    let mut s = format!(
        "`{}` ({} pair, {}, start {} mm before the obstacle{transfer}): ",
        case.name,
        STRENGTHS[case.pair],
        if case.training {
            "training"
        } else {
            "no training"
        },
        fmt_mm(case.gap_m),
    );
    let fences = atts
        .iter()
        .any(|a| case.obstacles[a.obstacle].height_mm.is_finite());
    if atts
        .iter()
        .any(|a| case.obstacles[a.obstacle].height_mm.is_nan())
    {
        let crossed: Vec<&str> = atts
            .iter()
            .filter(|a| a.trial.end == TrialEnd::Crossed)
            .map(|a| case.obstacles[a.obstacle].label.as_str())
            .collect();
        s += &format!(
            "crossed {} of {} ({}). ",
            crossed.len(),
            atts.len(),
            crossed.join(", ")
        );
    }
    if fences {
        s += &format!(
            "highest fence crossed with both legs {} mm{}, with at least one leg {} mm. ",
            both,
            thesis.map_or(String::new(), |t| format!(" (thesis {t})")),
            one
        );
    }
    // Why the metric stops where it does: the fence just above it (for the
    // other obstacle kinds, the first one not crossed), measured.
    let next = if fences {
        atts.iter()
            .filter(|a| case.obstacles[a.obstacle].height_mm > both)
            .min_by(|a, b| {
                let h = |x: &Attempt| case.obstacles[x.obstacle].height_mm;
                h(a).total_cmp(&h(b)).then(a.obstacle.cmp(&b.obstacle))
            })
    } else {
        atts.iter().find(|a| a.trial.end != TrialEnd::Crossed)
    };
    if let Some(at) = next {
        let tr = &at.trial;
        let all: Vec<&DepthStat> = tr
            .steps
            .iter()
            .flat_map(|s| &s.depths)
            .chain(tr.failed_search.iter().flatten())
            .collect();
        let peak = all
            .iter()
            .map(|d| d.peak_m)
            .fold(f64::NEG_INFINITY, f64::max);
        let deepest = all.iter().map(|d| d.depth).max().unwrap_or(0);
        let by_depth: Vec<String> = (0..=deepest)
            .filter_map(|d| {
                let p = all
                    .iter()
                    .filter(|x| x.depth == d)
                    .map(|x| x.peak_m)
                    .fold(f64::NEG_INFINITY, f64::max);
                p.is_finite().then(|| format!("{d}: {:.1}", 1000.0 * p))
            })
            .collect();
        let fails = tr.failed_search_failures();
        let why = if tr.end == TrialEnd::NoExecutableGait {
            format!(
                " Its last search found no executable gait among {} (up to depth {}): {}.",
                fails.iter().sum::<u32>(),
                tr.failed_search
                    .as_ref()
                    .map_or(0, |d| d.len().saturating_sub(1)),
                FAILURE_CLASSES
                    .iter()
                    .zip(fails)
                    .map(|(c, n)| format!("{n} {c}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        } else {
            String::new()
        };
        let o = &at.terrain.obstacles[0];
        let last = tr
            .steps
            .last()
            .and_then(|s| s.execution.result.as_ref().ok())
            .unwrap_or(&tr.start);
        let rel = |x: f64| format!("{:.1}", 1000.0 * (x - o.x));
        s += &format!(
            "{} {}: it ended `{}` after {} steps with {} feet across (at most {}), the support \
             foot at {} mm and the free foot at {} mm from its near edge (across beyond {} mm); \
             the highest the swinging foot rose in any gait its searches evaluated, executable or \
             not, was {:.1} mm (by modification depth, mm: {}).{why}",
            if fences {
                "The fence just above,"
            } else {
                "At the first not crossed,"
            },
            case.obstacles[at.obstacle].label,
            tr.end.name(),
            tr.steps.len(),
            last_across(model, last, at.beyond_x, &p.crossing),
            tr.most_feet_across,
            rel(last.foot[0]),
            rel(last.free_foot(model)[0]),
            rel(at.beyond_x),
            1000.0 * peak,
            by_depth.join(", ")
        );
    }
    s
}

fn last_across(model: &Model, w: &Walker, beyond_x: f64, p: &CrossingParams) -> u8 {
    p.crossed.feet_across(model, w, beyond_x)
}

const PANEL_MM: f64 = 80.0;

/// What a step executed: `gait k` (the repertoire's k-th, from 1) or its
/// modifications in order.
fn step_used(s: &TrialStep) -> String {
    if s.candidate.path.is_empty() {
        format!("gait {}", s.candidate.origin + 1)
    } else {
        mods(&s.candidate.path)
    }
}

/// A short mark for a step in a panel: `k: G<n>` and its modifications
/// in the key of [`MARK_KEY`], repeats run-length coded (`A↓3×2`).
fn step_mark(k: usize, s: &TrialStep) -> String {
    let short = |m: &Modification| match *m {
        Modification::Add(i) => format!("+{}", i + 1),
        Modification::Sub(i) => format!("-{}", i + 1),
        Modification::Shorten => "S".into(),
        Modification::Lengthen => "L".into(),
        Modification::AmplifyUp(i) => format!("A↑{}", i + 1),
        Modification::AmplifyDown(i) => format!("A↓{}", i + 1),
    };
    let mut parts = vec![format!("G{}", s.candidate.origin + 1)];
    let mut run: Option<(String, usize)> = None;
    for m in &s.candidate.path {
        let t = short(m);
        match &mut run {
            Some((r, n)) if *r == t => *n += 1,
            _ => {
                if let Some((r, n)) = run.take() {
                    parts.push(if n > 1 { format!("{r}×{n}") } else { r });
                }
                run = Some((t, 1));
            }
        }
    }
    if let Some((r, n)) = run {
        parts.push(if n > 1 { format!("{r}×{n}") } else { r });
    }
    let full = format!("{k}: {}", parts.join(" "));
    if full.chars().count() > 14 {
        let mut t: String = full.chars().take(13).collect();
        t.push('…');
        t
    } else {
        full
    }
}

/// The key of the step marks.
const MARK_KEY: &str = "k: step k's gait: Gn repertoire gait n, then +i/-i add/sub on motor i, \
                        A↑i/A↓i amplify up/down, S shorten, L lengthen (qualitative-steps.csv)";

/// Free-foot dots over the obstacle's profile, one panel per obstacle
/// (left to right in the case's order), one series per step number; each
/// panel is labelled with its obstacle and each step with what it used.
fn case_figures(model: &Model, case: &Case, atts: &[&Attempt]) -> Vec<Figure> {
    let fig = if case.figure.is_empty() {
        String::new()
    } else {
        format!("Figure {}: ", case.figure)
    };
    let stem = format!(
        "qualitative-{}{}",
        if case.figure.is_empty() {
            String::new()
        } else {
            format!("fig{}-", case.figure.replace('.', "-"))
        },
        case.name
    );
    let mut out = Vec::new();
    for view in ["pitch", "roll"] {
        let max_steps = atts.iter().map(|a| a.trial.steps.len()).max().unwrap_or(0);
        let mut series: Vec<Series> = (0..max_steps)
            .map(|k| Series {
                label: format!("step {}", k + 1),
                style: SeriesStyle::Points,
                points: Vec::new(),
            })
            .collect();
        // Per panel, its x and its steps' marks.
        let mut marks: Vec<(f64, Vec<String>)> = Vec::new();
        let mut top = f64::NEG_INFINITY;
        let mut bottom = f64::INFINITY;
        for (p, at) in atts.iter().enumerate() {
            let off = PANEL_MM * p as f64;
            let ox = at.terrain.obstacles[0].x;
            let oy = at.trial.start.foot[1];
            marks.push((
                off - 30.0,
                at.trial
                    .steps
                    .iter()
                    .enumerate()
                    .map(|(k, s)| step_mark(k + 1, s))
                    .collect(),
            ));
            for (k, s) in at.trial.steps.iter().enumerate() {
                let pts: Vec<(f64, f64)> = s
                    .execution
                    .trace
                    .iter()
                    .map(|w| {
                        let f = w.free_foot(model);
                        let h = if view == "pitch" {
                            1000.0 * (f[0] - ox)
                        } else {
                            1000.0 * (f[1] - oy)
                        };
                        (off + h, 1000.0 * f[2])
                    })
                    .collect();
                top = pts.iter().map(|p| p.1).fold(top, f64::max);
                bottom = pts.iter().map(|p| p.1).fold(bottom, f64::min);
                series[k].points.extend(pts);
            }
            let profile: Vec<(f64, f64)> = if view == "pitch" {
                (-40..=40)
                    .map(|i| {
                        let x = ox + f64::from(i) / 1000.0;
                        let s = at.terrain.surface(x);
                        (
                            off + f64::from(i),
                            if s.solid { 1000.0 * s.height } else { -10.0 },
                        )
                    })
                    .collect()
            } else {
                let h = 1000.0 * case.obstacles[at.obstacle].height.max(0.0);
                vec![(off - 30.0, h), (off + 30.0, h)]
            };
            top = profile.iter().map(|p| p.1).fold(top, f64::max);
            bottom = profile.iter().map(|p| p.1).fold(bottom, f64::min);
            series.push(Series {
                label: String::new(),
                style: if view == "pitch" {
                    SeriesStyle::Terrain
                } else {
                    SeriesStyle::Dashed
                },
                points: profile,
            });
        }
        // Above the data: each panel's obstacle, then its steps' marks,
        // one row each (a row is 1/25 of the data's height).
        let row = ((top - bottom) / 25.0).max(0.5);
        let rows = marks.iter().map(|m| m.1.len()).max().unwrap_or(0);
        let head = top + row * (rows as f64 + 2.0);
        series.push(Series {
            label: MARK_KEY.into(),
            style: SeriesStyle::Text,
            points: vec![(-30.0, head + 2.0 * row)],
        });
        for ((x, steps), at) in marks.into_iter().zip(atts) {
            series.push(Series {
                label: case.obstacles[at.obstacle].label.clone(),
                style: SeriesStyle::Text,
                points: vec![(x, head)],
            });
            for (k, m) in steps.into_iter().enumerate() {
                series.push(Series {
                    label: m,
                    style: SeriesStyle::Text,
                    points: vec![(x, head - row * (k as f64 + 1.0))],
                });
            }
        }
        let labels: Vec<&str> = atts
            .iter()
            .map(|a| case.obstacles[a.obstacle].label.as_str())
            .collect();
        out.push(Figure {
            name: format!("{stem}-{view}"),
            title: format!(
                "{fig}{}, {view}: free foot every 0.04 s, {} to {}",
                case.name,
                labels.first().copied().unwrap_or(""),
                labels.last().copied().unwrap_or("")
            ),
            x_label: if view == "pitch" {
                format!("x from the obstacle's near edge (mm), panels {PANEL_MM} mm apart")
            } else {
                format!("y from the support foot at the start (mm), panels {PANEL_MM} mm apart; dashed: fence top")
            },
            y_label: "free foot height (mm)".into(),
            series,
        });
    }
    out
}

/// The free foot's dots of each step, x from `ox`, labelled with what the
/// step executed.
fn step_dots(model: &Model, steps: &[TrialStep], ox: f64) -> Vec<Series> {
    steps
        .iter()
        .enumerate()
        .map(|(k, s)| Series {
            label: format!("step {}: {}", k + 1, step_used(s)),
            style: SeriesStyle::Points,
            points: s
                .execution
                .trace
                .iter()
                .map(|w| {
                    let f = w.free_foot(model);
                    (1000.0 * (f[0] - ox), 1000.0 * f[2])
                })
                .collect(),
        })
        .collect()
}

fn single_crossing_figure(model: &Model, case: &Case, at: &Attempt) -> Figure {
    let ox = at.terrain.obstacles[0].x;
    let mut series = step_dots(model, &at.trial.steps, ox);
    series.push(Series::ground(&at.terrain, ox, -40..=40));
    Figure {
        name: "qualitative-fig8-6-8-7-small-fence".into(),
        title: format!(
            "Figures 8.6-8.7: `{}` crosses the {} with modified gaits",
            case.name, case.obstacles[at.obstacle].label
        ),
        x_label: "x from the fence's near edge (mm)".into(),
        y_label: "free foot height (mm)".into(),
        series,
    }
}

/// Figures 8.6-8.7 as the thesis ran them: the crossing search from the
/// example gait of figure 8.1 alone, at its printed start, over the lowest
/// fence, without training.
fn example_crossing(c: &CrossContext, model: &Model) -> (Figure, String) {
    let q = c.params.example_start_deg.map(f64::to_radians);
    let start = Walker::at_origin(BipedState::at_rest(q));
    let h = c
        .params
        .fence_heights_m
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let spec = ObstacleSpec {
        kind: ObstacleKind::Wall,
        height: h,
        width: 0.0,
        label: format!("fence {} mm", fmt_mm(h)),
        height_mm: (1e6 * h).round() / 1e3,
    };
    let (terrain, beyond_x) = place(model, &start, &spec, c.params.gap_m);
    let mut repertoire = vec![EXAMPLE_GAIT.to_vec()];
    let tr = trial(
        model,
        &terrain,
        &c.example_table,
        &mut repertoire,
        start,
        beyond_x,
        &c.params.crossing,
        None,
    );
    let ox = terrain.obstacles[0].x;
    let mut series = step_dots(model, &tr.steps, ox);
    series.push(Series::ground(&terrain, ox, -40..=40));
    let outcome = match tr.end {
        TrialEnd::Crossed => "crosses".to_string(),
        e => format!("does not cross (`{}`)", e.name()),
    };
    let fig = Figure {
        name: "qualitative-fig8-6-8-7-example-gait".into(),
        title: format!(
            "Figures 8.6-8.7 from the example gait {}: the search {outcome} the {}",
            triplets(&EXAMPLE_GAIT),
            spec.label
        ),
        x_label: "x from the fence's near edge (mm)".into(),
        y_label: "free foot height (mm)".into(),
        series,
    };
    let nodes: u64 = tr
        .steps
        .iter()
        .flat_map(|s| &s.depths)
        .chain(tr.failed_search.iter().flatten())
        .map(|d| u64::from(d.nodes))
        .sum();
    let fails = tr.failed_search_failures();
    let why = if tr.end == TrialEnd::NoExecutableGait {
        format!(
            "; its last search found no executable gait: {}",
            FAILURE_CLASSES
                .iter()
                .zip(fails)
                .map(|(c, n)| format!("{n} {c}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    } else {
        String::new()
    };
    let note = format!(
        "Figures 8.6-8.7 as the thesis ran them (8.2.1: \"the search started from the gait displayed \
         in Figure 8.1\"): from the example gait {} alone, at its printed start read as degrees, \
         with a {} mm fence {} mm ahead of the front foot and no training, the search {}: it \
         ended `{}` after {} steps with at most {} feet across, evaluating {nodes} gaits ({}){why}. \
         `qualitative-fig8-6-8-7-small-fence` shows the strong pair's first crossing instead.",
        triplets(&EXAMPLE_GAIT),
        fmt_mm(h),
        fmt_mm(c.params.gap_m),
        if tr.end == TrialEnd::Crossed {
            "crosses it"
        } else {
            "does not cross it"
        },
        tr.end.name(),
        tr.steps.len(),
        tr.most_feet_across,
        if tr.steps.is_empty() {
            "no step".to_string()
        } else {
            tr.steps
                .iter()
                .enumerate()
                .map(|(k, s)| format!("step {}: {}", k + 1, step_used(s)))
                .collect::<Vec<_>>()
                .join("; ")
        }
    );
    (fig, note)
}

fn transfer_figure(model: &Model, case: &Case, approach: &CrossOutput, first: &Attempt) -> Figure {
    let ox = first.terrain.obstacles[0].x;
    let feet = |w: &Walker| {
        [(1000.0 * (w.foot[0] - ox), 0.0), {
            let f = w.free_foot(model);
            (1000.0 * (f[0] - ox), 1000.0 * f[2])
        }]
    };
    let mut series = Vec::new();
    for by in [TransferWalk::Controller, TransferWalk::Search] {
        let points: Vec<(f64, f64)> = approach
            .approach
            .iter()
            .zip(&approach.approach_by)
            .filter(|(_, b)| **b == by)
            .flat_map(|(w, _)| feet(w))
            .collect();
        if !points.is_empty() {
            series.push(Series {
                label: format!(
                    "feet at the approach's step ends ({})",
                    match by {
                        TransferWalk::Controller => "controller",
                        TransferWalk::Search => "search",
                    }
                ),
                style: SeriesStyle::Squares,
                points,
            });
        }
    }
    for (k, s) in first.trial.steps.iter().enumerate() {
        series.push(Series {
            label: format!("step {}: {}", k + 1, step_used(s)),
            style: SeriesStyle::Points,
            points: s
                .execution
                .trace
                .iter()
                .map(|w| {
                    let f = w.free_foot(model);
                    (1000.0 * (f[0] - ox), 1000.0 * f[2])
                })
                .collect(),
        });
    }
    series.push(Series::ground(&first.terrain, ox, -60..=40));
    let reached = match approach.approach_by.last() {
        Some(TransferWalk::Controller) => "with gaitfarm's controller",
        Some(TransferWalk::Search) => "with the search",
        None => "(no step walked)",
    };
    Figure {
        name: "qualitative-fig8-15-transfer-start".into(),
        title: format!(
            "Figure 8.15: the transfer start, reached by walking toward the fence {reached}; \
             then the attempt at the {}",
            case.obstacles[first.obstacle].label
        ),
        x_label: "x from the fence's near edge (mm)".into(),
        y_label: "height (mm)".into(),
        series,
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "qualitative",
    section: "8.1-8.3 (figures 8.1-8.17)",
    requires: &["linearise"],
    stages: &[erase::<Lift>(), erase::<Pairs>(), erase::<Cross>()],
    method: "Gaits are code triplets (8.1.2; `model.codes`). First a hill-climbing search over gaits \
             for foot height, with the modifications of 8.1.1 as operators, makes the strong and weak \
             pairs from the library's forward steps (`qualitative/lift`, `qualitative/pairs`: the gaits \
             whose peak clearance is nearest 10 mm and 6 mm; the second gait of a pair is climbed from \
             where the first ends). Everything in this experiment runs under the crossing sink limit \
             (`model.contact.crossing-max-sink-m`). Each crossing (`qualitative/cross`) starts from the \
             pair's start posture with the obstacle's near edge `gap-m` ahead of the front foot; each \
             step evaluates the repertoire, then every modification of every repertoire gait, then \
             hill-climbs from the best, until a depth holds an executable gait (every command runs and \
             the step ends where an exchange is feasible); the best executable one is executed. The \
             evaluation is the swinging foot's forward displacement; ties go to the first generated. A \
             trial stops when both feet stand beyond the obstacle, when no depth up to `max-depth` has \
             an executable gait, or after `max-steps` steps. Training keeps every executed gait in the \
             repertoire for the rest of the trial, whose fences grow from 2 to 20 mm. Cases without \
             training are one unit per fence, training cases one unit per trial. Transfer walks \
             `transfer-steps` steps toward the fence from the pair's start, then crosses from there: \
             with `transfer-walk = \"controller\"` (the default) it executes the pair's first gait \
             under gaitfarm's controller (`[gaitfarm-control]`: the thesis uses its chapter 7 gait \
             controller, which holds a named gait at most a few executions on this model) for as \
             many steps as the controller holds it, and the `transfer-search` search for the rest; \
             `qualitative-transfer.csv` says what walked each step. Departures: the thesis's 16 modifications are 14 here (it does not list \
             them); the pairs are found by this project's climb, not taken from the thesis's gaits; \
             transfer walks with gaitfarm's controller.",
};
