//! The obstacle space's coordinates of a walker: its inner state, its free
//! foot's height, and the obstacle it sees ahead.

use model::terrain::WALL_WIDTH_M;
use model::{Model, ObstacleKind, Terrain, Walker};

use super::params::WalkParams;

/// The dimensions of the obstacle space, in order: the inner state in the
/// thesis's order of 9.4 (η ζ θ ψ φ, rad), the free foot's height above
/// the ground under it (m), and the seen obstacle's distance ahead of the
/// support foot (m), height (m; a slope's gradient) and width (m).
pub const DIMS: [&str; 9] = [
    "eta",
    "zeta",
    "theta",
    "psi",
    "phi",
    "foot-height",
    "distance",
    "obstacle-height",
    "obstacle-width",
];

/// The inner state's dimensions among [`DIMS`].
pub const INNER: [usize; 5] = [0, 1, 2, 3, 4];
pub const FOOT_HEIGHT: usize = 5;
pub const DISTANCE: usize = 6;
pub const OBSTACLE_HEIGHT: usize = 7;
pub const OBSTACLE_WIDTH: usize = 8;

/// The distance read when no obstacle is seen, m.
pub const NO_OBSTACLE_M: f64 = 1.0;

/// The inner state of `w` in the thesis's order (η ζ θ ψ φ).
pub fn inner(w: &Walker) -> [f64; 5] {
    let q = w.state.q;
    [q[3], q[4], q[0], q[1], q[2]]
}

/// The obstacle-space coordinates of `w` on `terrain` (see [`DIMS`]).
pub fn coordinates(model: &Model, terrain: &Terrain, w: &Walker, p: &WalkParams) -> [f64; 9] {
    let mut c = [0.0; 9];
    c[..5].copy_from_slice(&inner(w));
    c[FOOT_HEIGHT] = w.clearance(model, terrain);
    let (d, h, wd) = seen(model, terrain, w, p).unwrap_or((NO_OBSTACLE_M, 0.0, 0.0));
    c[DISTANCE] = d;
    c[OBSTACLE_HEIGHT] = h;
    c[OBSTACLE_WIDTH] = wd;
    c
}

/// The obstacle the biped sees: distance of its near edge ahead of the
/// support foot, its height and width; `None` when the ground ahead is
/// level within `detect-m`.
pub(super) fn seen(
    model: &Model,
    terrain: &Terrain,
    w: &Walker,
    p: &WalkParams,
) -> Option<(f64, f64, f64)> {
    let support = w.foot[0];
    let free = w.free_foot(model)[0];
    let (rear, front) = (support.min(free), support.max(free));
    let ground = terrain.surface(support).height;
    let mm = ((front + p.look_ahead_m - rear) / 0.001).ceil().max(0.0) as u64;
    let differs = (0..=mm).any(|k| {
        let s = terrain.surface(rear + k as f64 * 0.001);
        !s.solid || (s.height - ground).abs() > p.detect_m
    });
    if !differs {
        return None;
    }
    let o = terrain
        .obstacles
        .iter()
        .filter(|o| o.beyond_x() > rear)
        .min_by(|a, b| a.x.total_cmp(&b.x))?;
    let width = match o.kind {
        ObstacleKind::Wall => WALL_WIDTH_M,
        ObstacleKind::Slope => 0.0,
        ObstacleKind::Ditch | ObstacleKind::Step => o.width,
    };
    Some((o.x - support, o.height, width))
}
