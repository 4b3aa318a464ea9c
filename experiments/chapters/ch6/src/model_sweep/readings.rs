//! The default readings: the ablation of the model of record and its
//! `gaitfarm` search, each option and departure switched in turn, and the
//! thesis's own search under every model reading and readings of its
//! evaluation.

use model::{Integrator, ModelParams, PsiAtExchange, PsiReading};
use skills::search::{Algorithm, FirstSupport, GoalKind, SearchParams, WeightSource};

use super::Inputs;

/// A reading: (name, model, search).
type Entry = (String, ModelParams, SearchParams);

/// A change to a search's settings.
type Change<'a> = dyn Fn(&mut SearchParams) + 'a;

/// The ablation: (name, model, search) with one change each.
pub(super) fn ablation(m: &Inputs) -> Vec<Entry> {
    let base = m.model;
    let search = m
        .searches
        .get("gaitfarm")
        .cloned()
        .unwrap_or_else(SearchParams::gaitfarm);
    let mut out = vec![(
        "model of record, gaitfarm search".to_owned(),
        base,
        search.clone(),
    )];
    out.extend(model_readings(base, &search));
    out.extend(search_readings(base, &search));
    out.push(("thesis search".into(), base, SearchParams::thesis(false)));
    out.push((
        "thesis search with backtracking".into(),
        base,
        SearchParams::thesis(true),
    ));
    let thesis = thesis_readings(base, &out);
    out.extend(thesis);
    out
}

/// The model options, each switched in turn under `search`.
fn model_readings(base: ModelParams, search: &SearchParams) -> Vec<Entry> {
    let mut out = Vec::new();
    let model = |name: &str, f: &dyn Fn(&mut ModelParams)| {
        let mut p = base;
        f(&mut p);
        (format!("model: {name}"), p, search.clone())
    };
    out.push(model("exact zero-order-hold integrator", &|p| {
        p.integrator = Integrator::Exact
    }));
    out.push(model("ψ kept at the exchange", &|p| {
        p.psi_at_exchange = PsiAtExchange::Keep
    }));
    out.push(model("ψ equation as printed", &|p| {
        p.psi_reading = PsiReading::AsPrinted
    }));
    // The crossing limit of chapters 8-10 (2 mm in the model of record).
    out.push(model(
        &format!(
            "foot may sink {} mm (the crossing limit)",
            1000.0 * base.contact.crossing_max_sink_m
        ),
        &|p| p.contact.max_sink_m = p.contact.crossing_max_sink_m,
    ));
    out.push(model("foot may sink 5 mm", &|p| {
        p.contact.max_sink_m = 0.005
    }));
    out.push(model("exchange window 2 mm", &|p| {
        p.contact.exchange_window_m = 0.002
    }));
    out.push(model("fall limit 0.35 rad", &|p| p.failure.fall_rad = 0.35));
    out
}

/// The search's departures from the thesis, each switched back in turn,
/// and the readings of gaitfarm's evaluation.
fn search_readings(base: ModelParams, search: &SearchParams) -> Vec<Entry> {
    let mut out = Vec::new();
    let departure = |name: &str, f: &dyn Fn(&mut SearchParams)| {
        let mut s = search.clone();
        f(&mut s);
        (format!("search: {name}"), base, s)
    };
    out.push(departure("greedy instead of beam", &|s| {
        s.algorithm = Algorithm::Greedy
    }));
    out.push(departure("beam of 5", &|s| s.beam_width = 5));
    out.push(departure("start-posture goal", &|s| {
        s.goal = GoalKind::StartPosture
    }));
    out.push(departure("no foot-placement term", &|s| {
        s.foot_placement = 0.0
    }));
    out.push(departure(
        "printed torques (u1 0.1, u2 0.6 neutral)",
        &|s| s.neutral_nm = None,
    ));
    out.push(departure("survival-time weights", &|s| {
        s.weights = WeightSource::Survival
    }));
    out.push(departure("no continuation check", &|s| s.lookahead = 0));
    // No motor moves θ or η (4.1, 4.4): every state of a beam layer has
    // the same, so their terms rank only one step length against another.
    // With k = 1 the foot-placement terms are the next support leg's
    // divergent components, θ + θ'/ω and η + η'/ω (the capture point).
    // (Under the survival-time weights, which the run computes later, the
    // θ and η readings are left out.)
    let unweighted = match search.weights {
        WeightSource::Unit => Some([1.0; 7]),
        WeightSource::Fixed(w) => Some(w),
        WeightSource::Survival => None,
    }
    .map(|mut w| {
        w[0] = 0.0;
        w[3] = 0.0;
        WeightSource::Fixed(w)
    });
    if let Some(w) = &unweighted {
        out.push(departure("θ and η unweighted", &|s| {
            s.weights = w.clone()
        }));
    }
    out.push(departure("foot-placement k = 1", &|s| {
        s.foot_placement = 1.0
    }));
    if let Some(w) = &unweighted {
        out.push(departure(
            "θ and η unweighted, k = 1 (the capture-point evaluation)",
            &|s| {
                s.weights = w.clone();
                s.foot_placement = 1.0;
            },
        ));
    }
    // The walks that fail are not lost at a later step's choice of end
    // (taking back up to 100 steps per walk, `step-backtracks`, changes
    // one walk by one step); standing on the other foot first rescues
    // some of them.
    out.push(departure("either foot first", &|s| {
        s.first_support = FirstSupport::EitherFoot
    }));
    if let Some(w) = &unweighted {
        out.push(departure(
            "the capture-point evaluation, either foot first",
            &|s| {
                s.weights = w.clone();
                s.foot_placement = 1.0;
                s.first_support = FirstSupport::EitherFoot;
            },
        ));
    }
    out
}

/// The thesis's own greedy search, plain and with backtracking, under
/// every model reading among `so_far` and under readings of its
/// evaluation.
fn thesis_readings(base: ModelParams, so_far: &[Entry]) -> Vec<Entry> {
    let mut out = Vec::new();
    let models: Vec<(String, ModelParams)> = so_far
        .iter()
        .filter(|(name, ..)| name.starts_with("model: "))
        .map(|(name, p, _)| (name["model: ".len()..].to_owned(), *p))
        .collect();
    let evaluations: [(&str, &Change<'_>); 5] = [
        ("unit weights", &|s| s.weights = WeightSource::Unit),
        ("heights in m", &|s| s.height_unit_m = Some(1.0)),
        ("heights in mm", &|s| s.height_unit_m = Some(0.001)),
        (
            // 6.2.4's step lasts about 0.2 s: a local minimum ends a step
            // only from then on.
            "a step ends at a local minimum after 0.2 s",
            &|s| s.min_slices = (0.2 / base.dt_s).round().max(1.0) as u64,
        ),
        ("centred torques (gaitfarm's)", &|s| {
            s.neutral_nm = SearchParams::gaitfarm().neutral_nm
        }),
    ];
    for backtrack in [false, true] {
        let label = if backtrack {
            "thesis search with backtracking"
        } else {
            "thesis search"
        };
        for (name, p) in &models {
            out.push((
                format!("{label}, model: {name}"),
                *p,
                SearchParams::thesis(backtrack),
            ));
        }
        for (name, f) in &evaluations {
            let mut s = SearchParams::thesis(backtrack);
            f(&mut s);
            out.push((format!("{label}, evaluation: {name}"), base, s));
        }
    }
    out
}
