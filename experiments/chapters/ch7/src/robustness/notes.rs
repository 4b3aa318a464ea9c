//! The experiment's note: how far each controller copes with each change.

use super::Summary;

/// The note on the gait `gait`, at most `repetitions` executions per run,
/// and its `controllers` (open loop not among them).
pub(super) fn robustness(gait: &str, repetitions: u64, controllers: &[Summary]) -> String {
    let parts: Vec<String> = controllers.iter().map(controller_part).collect();
    format!(
        "Gait `{}` from its own start, at most {} executions per run. A controller copes \
         with a change of size X when, for every swept change no larger than X (both signs), \
         it still holds the gait for all {} executions; the metric is the smaller tolerated \
         responsiveness error of the thesis's two controllers, and 0 when a controller does not hold \
         the gait even undisturbed. As a relative measure, the table also gives the largest \
         change under which each controller survives no fewer executions than undisturbed: \
         {}. The thesis's controllers coped with speed errors below about 10% and with \
         perception offsets up to their tolerances, the positional one better.{}",
        gait,
        repetitions,
        repetitions,
        if parts.is_empty() {
            "The run has no controller".to_owned()
        } else {
            let mut s = parts.join("; ");
            if let Some(f) = s.get_mut(0..1) {
                f.make_ascii_uppercase();
            }
            s
        },
        if controllers.iter().any(|t| t.undisturbed < repetitions) {
            " The difference: here a controller that does not hold the gait even undisturbed \
             tolerates no change by that measure, and against its own short undisturbed run a \
             change can lengthen as well as shorten it."
        } else {
            ""
        },
    )
}

/// What one controller kept, as a clause of the note.
fn controller_part(s: &Summary) -> String {
    let (name, base, tv, tp) = (s.name, s.undisturbed, s.kept_velocity, s.kept_perception);
    let up_to = |t: f64, what: &str, shown: String| {
        if t > 0.0 {
            format!("up to a {what} of ±{shown}")
        } else {
            format!("not even at the smallest swept {what}")
        }
    };
    format!(
        "the {name} controller survived {base} executions undisturbed and kept that \
         {} and {} (on average {:.1} executions on a slower robot, X < 0, and {:.1} \
         on a faster one)",
        up_to(tv, "responsiveness error", format!("{:.0}%", 100.0 * tv)),
        up_to(tp, "perception offset", format!("{tp:.3} rad")),
        s.slower,
        s.faster
    )
}
