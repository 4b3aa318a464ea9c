//! The experiment's note: how long random sequences survived, and which
//! parameters weigh above the highest threshold.

use model::space::NAMES;

/// Sequences of `command_length` commands survived `mean_survival` slices
/// on average; `inner` are the base parameters above `top`.
pub(super) fn tests(command_length: u64, mean_survival: f64, top: f64, inner: &[usize]) -> String {
    let names = |ds: &[usize]| ds.iter().map(|&d| NAMES[d]).collect::<Vec<_>>().join(", ");
    let angles: Vec<usize> = (0..5).collect();
    let same = inner == angles;
    format!(
        "Random sequences of {} commands survived {mean_survival:.1} slices on average. Above θ = \
         {top}: {{{}}} ({} parameters){}; the thesis found the 5 angles {{theta, psi, phi, eta, \
         zeta}}.",
        command_length,
        names(inner),
        inner.len(),
        if same {
            ", the same set as the thesis"
        } else {
            ""
        },
    )
}
