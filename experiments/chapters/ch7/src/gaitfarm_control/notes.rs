//! The notes of `hold`: how long each controller holds each gait beside
//! the return map's ρ, and gaitfarm's controller under 7.3's faults.

use skills::gaits::Gait;

use super::{GaitFaults, HoldOutcome};

/// Every gait under every controller (`names`, `per` of them per gait),
/// at most `hold_repetitions` executions.
pub(super) fn hold(
    gaits: &[Gait],
    names: &[String],
    outputs: &[HoldOutcome],
    hold_repetitions: u64,
) -> String {
    let per = names.len();
    let held = |k: usize| {
        outputs
            .iter()
            .skip(k)
            .step_by(per)
            .filter(|o| o.repeats >= hold_repetitions)
            .count()
    };
    let line: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let reps: Vec<String> = outputs
                .iter()
                .skip(k)
                .step_by(per)
                .map(|o| o.repeats.to_string())
                .collect();
            format!("{n} {}", reps.join("/"))
        })
        .collect();
    let rhos: Vec<String> = outputs
        .iter()
        .step_by(per)
        .zip(gaits)
        .map(|(o, g)| format!("{} {:.2}", g.name, o.rho))
        .collect();
    let closed: Vec<String> = outputs
        .iter()
        .skip(per - 1)
        .step_by(per)
        .map(|o| format!("{:.2}", o.rho))
        .collect();
    format!(
        "Each named gait from its own start, at most {} executions, open loop and under each \
         controller (gaits {}): executions {}. gaitfarm's controller held {} of {} gaits for \
         all {} executions. The return map of one execution has spectral radius ρ = {} open \
         loop; the bang-bang controllers correct nothing while the deviations are inside \
         their tolerances, so near the gait they leave the open-loop ρ, while gaitfarm's \
         step-to-step feedback brings it to {} (closed loop, with the support foot's height). \
         The prediction log(0.5 rad / closure residual) / log ρ is beside each measured count \
         in `gaitfarm-control-hold.csv`: with ρ > 1 no correction slice by slice from the \
         angles alone keeps a gait whose residual is not closed, with ρ < 1 any residual \
         decays.",
        hold_repetitions,
        gaits
            .iter()
            .map(|g| g.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        line.join("; "),
        held(per - 1),
        gaits.len(),
        hold_repetitions,
        rhos.join(", "),
        closed.join(", "),
    )
}

/// gaitfarm's controller under 7.3's faults on every gait it was swept
/// on; none when it was swept on none.
pub(super) fn faults(faults: &[GaitFaults], repetitions: u64) -> Option<String> {
    let coped: Vec<String> = faults
        .iter()
        .map(|f| {
            let (tv, tp) = (f.velocity, f.perception);
            format!("{} ±{:.0}% and ±{tp:.3} rad", f.gait, 100.0 * tv)
        })
        .collect();
    if coped.is_empty() {
        return None;
    }
    Some(format!(
        "7.3's faults on every named gait under gaitfarm's controller \
         (`gaitfarm-control-faults.csv`; robustness sweeps only `[control] gait`): it held \
         all {} executions for every swept responsiveness error and perception offset up \
         to {}.",
        repetitions,
        coped.join(", ")
    ))
}
