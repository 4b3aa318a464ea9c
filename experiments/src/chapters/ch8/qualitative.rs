//! Chapter 8's experiments: lifting gaits, then crossing fences of 2 to 20
//! mm (strong and weak pairs, without and with training, 5 mm closer and
//! further, transfer) and every other obstacle kind, by searching over
//! modified gaits.

use serde::{Deserialize, Serialize};

use crate::base::check::Checker;
use crate::base::rng::UnitRng;
use crate::model::{BipedState, Model, ModelParams, Obstacle, ObstacleKind, Terrain, Walker};
use crate::skills::codes::{CodeTable, Codes, EXAMPLE_GAIT, triplets};
use crate::skills::crossing::{
    CrossingParams, DepthStat, Execution, FAILURE_CLASSES, TrainingKeeps, Trial, TrialEnd, trial,
    usage,
};
use crate::skills::exemplars::{EXEMPLARS_FILE, Exemplar, ExemplarLibrary, ExemplarStep};
use crate::skills::gaits::Direction;
use crate::skills::lift::{
    Base, Climb, LiftParams, Lifted, Pair, QualitativeArtifacts, climb, nearest,
};
use crate::skills::modify::Modification;
use crate::skills::search::{SearchParams, Searcher, walk, weights_for};
use crate::stage::readout::{Animation, Departure};
use crate::stage::{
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
    /// Transfer (8.2.3): the search the biped walks toward the obstacle
    /// with, and for how many steps, before it crosses.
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
    pub(crate) fn check(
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

/// What `qualitative` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: std::collections::BTreeMap<String, SearchParams>,
    pub qualitative: QualitativeParams,
}

const STRENGTHS: [&str; 2] = ["strong", "weak"];

fn bases_of(m: &Inputs, a: &Artifacts) -> Vec<Base> {
    let mut gaits: Vec<&crate::skills::gaits::Gait> = Vec::new();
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
        out.notes.push(format!(
            "Lifting gaits: the climb over modified gaits started from {} forward base steps \
             (the named forward gaits and gait discovery's candidates whose recorded commands are \
             codes); as recorded they lift the swinging foot at most {:.1} mm (peak clearance; {}). \
             It evaluated {} executable gaits; the highest lifts the foot {:.1} mm. \
             `qualitative-lift.csv` gives the peak at each depth of each climb.",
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
                    out.notes.push(format!(
                        "The {} pair: {} lifts the swinging foot {:.1} mm and steps {:.1} mm; {} (from \
                         where it ends) lifts it {:.1} mm and steps {:.1} mm (target {:.0} mm, 8.2.1). \
                         Both are climbed from `{}`; neither lets the foot below {:.1} mm.",
                        STRENGTHS[k],
                        triplets(&f.codes),
                        1000.0 * f.peak_m,
                        1000.0 * f.step_m,
                        triplets(&s.codes),
                        1000.0 * s.peak_m,
                        1000.0 * s.step_m,
                        1000.0 * [c.params.lift.strong_m, c.params.lift.weak_m][k],
                        c.bases[*bi].name,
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
        a.qualitative.get_or_insert_with(Default::default).pairs = pairs;
    }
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
    /// Transfer: the step ends of the walk toward the obstacle.
    pub approach: Vec<Walker>,
    pub attempts: Vec<Attempt>,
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
        let flat = Terrain::flat();
        let mut start = Walker::at_origin(pair.start);
        let mut approach = Vec::new();
        if case.transfer {
            let s = Searcher::new(
                &model,
                &flat,
                &c.transfer_search,
                c.transfer_weights,
                &start,
            );
            let w = walk(&s, start, c.params.transfer_steps);
            approach = w.steps.iter().map(|s| s.end).collect();
            if let Some(last) = approach.last() {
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
        CrossOutput { approach, attempts }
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
    let mut approach: Vec<Option<&Vec<Walker>>> = vec![None; c.cases.len()];
    for (o, &(ci, _)) in outputs.iter().zip(&c.units) {
        by_case[ci].extend(o.attempts.iter());
        if c.cases[ci].transfer && approach[ci].is_none() {
            approach[ci] = Some(&o.approach);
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
        let thesis = metric.map(|k| crate::stage::thesis::value("qualitative", k));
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
                .push(crate::stage::thesis::metric("qualitative", k, both));
        }
        let walked = approach[ci].map_or(0, |a| a.len());
        out.notes.push(case_note(
            case,
            atts,
            both,
            one,
            thesis,
            walked,
            &c.params.transfer_search,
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
         across\") is the swinging foot's forward displacement, to the end of the step or to the \
         last slice before a failure; ties in the hill climb go to the gait generated first \
         (repertoire order, then add, sub, shorten, lengthen, amplify-up, amplify-down, motors \
         1-3), and no gait is evaluated twice in one search; a search gives up after depth {} \
         (`crossing.max-depth`), a crossing after {} executed gaits (`crossing.max-steps`, the \
         step limit); a foot is across when it stands beyond a fence's or trench's far edge or a \
         step's or slope's near edge at a step end, and an obstacle is crossed when both feet are; \
         the obstacle's near edge is {} mm ahead of the front foot (`gap-m`), closer and further \
         by {} mm; training keeps `{}` gaits; transfer walks {} steps with the `{}` search first; \
         a modified gait has at most {} slices; the free foot may sink {} mm (the crossing limit).",
        p.crossing.max_depth,
        p.crossing.max_steps,
        fmt_mm(p.gap_m),
        fmt_mm(p.shift_m),
        match p.training_keeps {
            TrainingKeeps::Executed => "executed",
            TrainingKeeps::Crossings => "crossings",
        },
        p.transfer_steps,
        p.transfer_search,
        p.crossing.max_slices,
        fmt_mm(c.model.contact.max_sink_m),
    ));
    out.tables
        .extend([summary, trials, steps_t, depths_t, usage_t]);
    let lib = ExemplarLibrary::new(c.model.dt_s, exemplars);
    out.documents.push(Document {
        name: EXEMPLARS_FILE.into(),
        text: lib.to_toml(),
    });
    a.qualitative.get_or_insert_with(Default::default).exemplars = Some(lib);
}

fn case_note(
    case: &Case,
    atts: &[&Attempt],
    both: f64,
    one: f64,
    thesis: Option<crate::stage::thesis::ThesisValue>,
    walked: usize,
    search: &str,
) -> String {
    let mut s = format!(
        "`{}` ({} pair, {}, start {} mm before the obstacle{}): ",
        case.name,
        STRENGTHS[case.pair],
        if case.training {
            "training"
        } else {
            "no training"
        },
        fmt_mm(case.gap_m),
        if case.transfer {
            format!(
                ", after walking {walked} steps toward it with the `{search}` search, not with a \
                 chapter 7 controller: on this model neither controller holds a gait (see \
                 inertial-control)"
            )
        } else {
            String::new()
        },
    );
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
    if atts
        .iter()
        .any(|a| case.obstacles[a.obstacle].height_mm.is_finite())
    {
        s += &format!(
            "highest fence crossed with both legs {} mm{}, with at least one leg {} mm. ",
            both,
            thesis.map_or(String::new(), |t| format!(" (thesis {t})")),
            one
        );
    }
    // The first obstacle not crossed: why, measured.
    if let Some(at) = atts.iter().find(|a| a.trial.end != TrialEnd::Crossed) {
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
        let mut fails = [0u32; 4];
        for d in tr.failed_search.iter().flatten() {
            for (f, n) in fails.iter_mut().zip(d.failures) {
                *f += n;
            }
        }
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
        s += &format!(
            "At the {} it ended `{}` after {} steps with {} feet across; the highest the swinging \
             foot rose in any gait its searches evaluated was {:.1} mm (by modification depth, mm: {}).{why}",
            case.obstacles[at.obstacle].label,
            tr.end.name(),
            tr.steps.len(),
            tr.most_feet_across,
            1000.0 * peak,
            by_depth.join(", ")
        );
    }
    s
}

const PANEL_MM: f64 = 80.0;

/// Free-foot dots over the obstacle's profile, one panel per obstacle
/// (left to right in the case's order), one series per step number.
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
        for (p, at) in atts.iter().enumerate() {
            let off = PANEL_MM * p as f64;
            let ox = at.terrain.obstacles[0].x;
            let oy = at.trial.start.foot[1];
            for (k, s) in at.trial.steps.iter().enumerate() {
                for w in &s.execution.trace {
                    let f = w.free_foot(model);
                    let h = if view == "pitch" {
                        1000.0 * (f[0] - ox)
                    } else {
                        1000.0 * (f[1] - oy)
                    };
                    series[k].points.push((off + h, 1000.0 * f[2]));
                }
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

fn single_crossing_figure(model: &Model, case: &Case, at: &Attempt) -> Figure {
    let ox = at.terrain.obstacles[0].x;
    let mut series: Vec<Series> = at
        .trial
        .steps
        .iter()
        .enumerate()
        .map(|(k, s)| Series {
            label: format!(
                "step {}: {}",
                k + 1,
                if s.candidate.path.is_empty() {
                    "gait".into()
                } else {
                    mods(&s.candidate.path)
                }
            ),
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
        .collect();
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

fn transfer_figure(model: &Model, case: &Case, approach: &[Walker], first: &Attempt) -> Figure {
    let ox = first.terrain.obstacles[0].x;
    let feet = |w: &Walker| {
        [(1000.0 * (w.foot[0] - ox), 0.0), {
            let f = w.free_foot(model);
            (1000.0 * (f[0] - ox), 1000.0 * f[2])
        }]
    };
    let mut series = vec![Series {
        label: "feet at the approach's step ends".into(),
        style: SeriesStyle::Squares,
        points: approach.iter().flat_map(feet).collect(),
    }];
    for (k, s) in first.trial.steps.iter().enumerate() {
        series.push(Series {
            label: format!(
                "attempt at the {}: step {}",
                case.obstacles[first.obstacle].label,
                k + 1
            ),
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
    Figure {
        name: "qualitative-fig8-15-transfer-start".into(),
        title:
            "Figure 8.15: the transfer start, reached by walking toward the fence with the search"
                .into(),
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
             `transfer-steps` steps with the `transfer-search` search (gaitfarm's beam search: chapter \
             7's controllers do not hold a gait on this model) from the pair's start, then crosses from \
             there. Departures: the thesis's 16 modifications are 14 here (it does not list them); the \
             pairs are found by this project's climb, not taken from the thesis's gaits.",
};
