//! The tables of `hold`: every gait under every controller
//! (`gaitfarm-control-hold`), gaitfarm's designs
//! (`gaitfarm-control-design`) and its tolerances of 7.3's faults
//! (`gaitfarm-control-faults`).

use skills::gaits::Gait;
use skills::return_map::predicted_repeats;
use stage::Table;

use super::{GaitFaults, HoldOutcome};

/// One row per unit: gait `u / per` under controller `names[u % per]`,
/// beside the return map's prediction for a fall at `fall_rad`.
pub(super) fn hold(
    gaits: &[Gait],
    names: &[String],
    outputs: &[HoldOutcome],
    fall_rad: f64,
    hold_repetitions: u64,
) -> Table {
    let per = names.len();
    let mut t = Table::new(
        "gaitfarm-control-hold",
        &[
            "gait",
            "slices",
            "controller",
            "rho",
            "closure_residual",
            "predicted_repeats",
            "repeats",
            "capped_at",
            "failure",
            "corrected_slices",
            "clamped_slices",
        ],
    );
    for (u, o) in outputs.iter().enumerate() {
        let g = &gaits[u / per];
        t.push(vec![
            g.name.as_str().into(),
            g.commands.len().into(),
            names[u % per].as_str().into(),
            o.rho.into(),
            o.residual.into(),
            predicted_repeats(o.rho, o.residual, fall_rad).into(),
            o.repeats.into(),
            hold_repetitions.into(),
            o.failure.clone().unwrap_or("none".into()).into(),
            o.corrected_slices.into(),
            o.clamped_slices.into(),
        ]);
    }
    t
}

/// One row per gait that gaitfarm's controller has a design for.
pub(super) fn designs(gaits: &[Gait], per: usize, outputs: &[HoldOutcome]) -> Table {
    let mut designs = Table::new(
        "gaitfarm-control-design",
        &[
            "gait",
            "fixed_point_closure",
            "gauss_newton_iterations",
            "start_shift",
            "torque_shift_nm",
            "open_loop_rho",
            "closed_loop_rho",
            "max_offset_nm",
            "stored_step_mm",
            "step_held",
            "held_step_mm",
            "walked_mean_step_mm",
            "walked_executions",
        ],
    );
    for (u, o) in outputs.iter().enumerate() {
        let g = &gaits[u / per];
        if let Some(Ok(d)) = &o.design {
            designs.push(vec![
                g.name.as_str().into(),
                d.closure.into(),
                d.iterations.into(),
                d.start_shift.into(),
                d.torque_shift_nm.into(),
                d.open_loop_radius.into(),
                d.closed_loop_radius.into(),
                d.feedback.max_offset_nm.into(),
                (1000.0 * g.step_length_m).into(),
                i64::from(d.step_held).into(),
                (1000.0 * d.held_step_m).into(),
                if o.repeats > 0 {
                    (1000.0 * o.distance_m / o.repeats as f64).into()
                } else {
                    f64::NAN.into()
                },
                o.repeats.into(),
            ]);
        }
    }
    designs
}

/// One row per gait swept, capped at `repetitions` executions.
pub(super) fn faults(faults: &[GaitFaults], repetitions: u64) -> Table {
    let mut t = Table::new(
        "gaitfarm-control-faults",
        &[
            "gait",
            "repeats_undisturbed",
            "tolerated_velocity_error",
            "tolerated_perception_offset_rad",
            "tolerated_random_velocity_error",
            "tolerated_sense_noise_rad",
            "tolerated_sense_noise_rad_estimated",
            "noisy_executions_held",
            "noisy_executions_held_estimated",
            "capped_at",
            "clamped_slices",
        ],
    );
    for f in faults {
        t.push(vec![
            f.gait.into(),
            f.repeats.min(repetitions).into(),
            f.velocity.into(),
            f.perception.into(),
            f.random_velocity.into(),
            f.sense_noise.into(),
            f.sense_noise_estimated.into(),
            f.noisy_held[0].into(),
            f.noisy_held[1].into(),
            repetitions.into(),
            f.clamped_slices.into(),
        ]);
    }
    t
}
