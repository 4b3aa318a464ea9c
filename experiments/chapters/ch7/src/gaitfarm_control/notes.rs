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

/// gaitfarm's controller under random faults: per-slice responsiveness
/// error and noisy senses (raw readings and through the estimator), and
/// the executions held under `held-noise-rad`.
pub(super) fn random_faults(
    faults: &[GaitFaults],
    repetitions: u64,
    held_noise_rad: f64,
    rate_noise_per_angle: f64,
    hold_repetitions: u64,
) -> Option<String> {
    if faults.is_empty() {
        return None;
    }
    let each =
        |f: &dyn Fn(&GaitFaults) -> String| faults.iter().map(f).collect::<Vec<_>>().join(", ");
    Some(format!(
        "Faults as they come (`gaitfarm-control-faults.csv`, every trial of each size holding all \
         {repetitions} executions): the responsiveness error drawn anew at every slice, tolerated \
         up to {}; independent noise on every perceived angle (± x rad) and rate (± {:.0}x rad/s) \
         at every slice, tolerated up to x = {} on the raw readings and {} through the Kalman \
         filter. Under ±{held_noise_rad} rad and ±{:.2} rad/s, the fewest executions of \
         {hold_repetitions} held over the seeds: {} (raw / estimated).",
        each(&|f| format!("{} ±{:.0}%", f.gait, 100.0 * f.random_velocity)),
        rate_noise_per_angle,
        each(&|f| format!("{} {:.4}", f.gait, f.sense_noise)),
        each(&|f| format!("{} {:.4}", f.gait, f.sense_noise_estimated)),
        rate_noise_per_angle * held_noise_rad,
        each(&|f| format!("{} {} / {}", f.gait, f.noisy_held[0], f.noisy_held[1])),
    ))
}

/// Each gait's controller: the step of the fixed point it holds beside the
/// stored gait's, and which are more than 10% off.
pub(super) fn steps(gaits: &[Gait], per: usize, outputs: &[HoldOutcome]) -> Option<String> {
    let mut parts = Vec::new();
    let mut off = Vec::new();
    for (u, o) in outputs.iter().enumerate().skip(per - 1).step_by(per) {
        let (g, Some(Ok(d))) = (&gaits[u / per], &o.design) else {
            continue;
        };
        let (held, stored) = (d.held_step_m, g.step_length_m);
        parts.push(format!(
            "{} {:+.1} mm (stored {:+.1} mm)",
            g.name,
            1000.0 * held,
            1000.0 * stored
        ));
        if (held - stored).abs() > 0.1 * stored.abs() {
            off.push(g.name.as_str());
        }
    }
    if parts.is_empty() {
        return None;
    }
    Some(format!(
        "Each gait has its own controller (`gaitfarm-controller.toml`, by gait; `gaitfarm walk DIR \
         --gait NAME --controller gaitfarm` walks NAME under its own). Each holds its gait's fixed \
         point, the start and torques nearest the stored gait that close one execution at the \
         stored step (`hold-step`) within the motors' range of codes 0-9, which steps {}. {}",
        parts.join(", "),
        if off.is_empty() {
            "Every held step is within 10% of the stored one.".to_owned()
        } else {
            format!(
                "More than 10% from the stored step: {} — no fixed point at the stored step \
                 closes and executes within the motors' range, so the controller holds the \
                 nearest fixed point, a different gait.",
                off.join(", ")
            )
        }
    ))
}
