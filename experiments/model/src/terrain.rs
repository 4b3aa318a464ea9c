//! The ground: a plane with walls (fences), ditches (trenches), steps and
//! slopes across the direction of walking (thesis 5.5.1), and rough terrain
//! made of concatenated slopes (10.2). Heights add up where obstacles
//! overlap.

use rand::Rng;
use serde::{Deserialize, Serialize};

/// A wall's width is fixed by construction (5.5.1); its `width` parameter is
/// never read.
pub const WALL_WIDTH_M: f64 = 0.01;

/// The four obstacle kinds of 5.5.1, in the thesis's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ObstacleKind {
    Wall = 0,
    Ditch = 1,
    Step = 2,
    Slope = 3,
}

impl ObstacleKind {
    pub const ALL: [ObstacleKind; 4] = [
        ObstacleKind::Wall,
        ObstacleKind::Ditch,
        ObstacleKind::Step,
        ObstacleKind::Slope,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            ObstacleKind::Wall => "wall",
            ObstacleKind::Ditch => "ditch",
            ObstacleKind::Step => "step",
            ObstacleKind::Slope => "slope",
        }
    }
}

/// One obstacle, starting at world `x` (m) and extending forward.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    pub kind: ObstacleKind,
    /// Near edge, m.
    pub x: f64,
    /// Wall: height, m. Ditch: depth, m (not read: ditches are bottomless).
    /// Step: height, m (negative: a step down). Slope: gradient, m/m.
    pub height: f64,
    /// Wall: not read ([`WALL_WIDTH_M`]). Ditch: width, m. Step: length of
    /// the raised (or lowered) part, m. Slope: not read (slopes continue).
    pub width: f64,
}

impl Obstacle {
    /// Where the obstacle ends, m (slopes never end).
    pub fn far_x(&self) -> f64 {
        match self.kind {
            ObstacleKind::Wall => self.x + WALL_WIDTH_M,
            ObstacleKind::Ditch | ObstacleKind::Step => self.x + self.width.max(0.0),
            ObstacleKind::Slope => f64::INFINITY,
        }
    }
}

impl Obstacle {
    /// A foot standing beyond this world x has crossed the obstacle: a
    /// fence's or trench's far edge, a step's or slope's near edge.
    pub fn beyond_x(&self) -> f64 {
        match self.kind {
            ObstacleKind::Wall | ObstacleKind::Ditch => self.far_x(),
            ObstacleKind::Step | ObstacleKind::Slope => self.x,
        }
    }
}

/// The ground under a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Height of the surface, m (over a ditch: the height of its rims).
    pub height: f64,
    /// False over a ditch: there is nothing to stand on.
    pub solid: bool,
}

/// A course of obstacles on an otherwise flat plane at height 0.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Terrain {
    pub obstacles: Vec<Obstacle>,
}

impl Terrain {
    pub fn flat() -> Self {
        Terrain::default()
    }

    pub fn surface(&self, x: f64) -> Surface {
        let mut s = Surface {
            height: 0.0,
            solid: true,
        };
        for o in &self.obstacles {
            match o.kind {
                ObstacleKind::Wall | ObstacleKind::Step => {
                    if x >= o.x && x < o.far_x() {
                        s.height += o.height;
                    }
                }
                ObstacleKind::Ditch => {
                    if x > o.x && x < o.far_x() {
                        s.solid = false;
                    }
                }
                ObstacleKind::Slope => {
                    if x > o.x {
                        s.height += o.height * (x - o.x);
                    }
                }
            }
        }
        s
    }

    /// The gradient of the ground at `x` (m/m): the slopes' gradients that
    /// hold there (steps, fences and trenches have none; their faces are
    /// vertical).
    pub fn gradient(&self, x: f64) -> f64 {
        self.obstacles
            .iter()
            .filter(|o| o.kind == ObstacleKind::Slope && x > o.x)
            .map(|o| o.height)
            .sum()
    }

    /// The first vertical face a point moving from `(x0, z0)` to `(x1, z1)`
    /// runs into: a face blocks motion from its low side to its high side
    /// below the high side's top (a ditch's far wall reaches down forever).
    pub fn blocking_face(
        &self,
        (x0, z0): (f64, f64),
        (x1, z1): (f64, f64),
    ) -> Option<ObstacleKind> {
        if x0 == x1 {
            return None;
        }
        let (lo, hi) = if x0 < x1 { (x0, x1) } else { (x1, x0) };
        let eps = 1e-9;
        let mut hit: Option<(f64, ObstacleKind)> = None;
        for o in &self.obstacles {
            if o.kind == ObstacleKind::Slope {
                continue;
            }
            for edge in [o.x, o.far_x()] {
                if !(edge > lo && edge <= hi) {
                    continue;
                }
                let before = self.surface(if x1 > x0 { edge - eps } else { edge + eps });
                let after = self.surface(if x1 > x0 { edge + eps } else { edge - eps });
                let h = |s: Surface| if s.solid { s.height } else { f64::NEG_INFINITY };
                if h(after) <= h(before) {
                    continue;
                }
                let t = (edge - x0) / (x1 - x0);
                let z = z0 + t * (z1 - z0);
                if z < h(after) {
                    let dist = (edge - x0).abs();
                    if hit.is_none_or(|(d, _)| dist < d) {
                        hit = Some((dist, o.kind));
                    }
                }
            }
        }
        hit.map(|(_, k)| k)
    }

    /// The terrain as seen up to world `x_max`: the obstacles whose near
    /// edge lies at or before it, the ground beyond continuing as they
    /// leave it (a robot's view of the ground within its sensing range).
    pub fn seen_up_to(&self, x_max: f64) -> Terrain {
        Terrain {
            obstacles: self
                .obstacles
                .iter()
                .filter(|o| o.x <= x_max)
                .copied()
                .collect(),
        }
    }

    /// The nearest obstacle of `kind` not yet passed at world `x`: the one
    /// with the smallest near edge among those whose far edge lies ahead.
    pub fn nearest(&self, kind: ObstacleKind, x: f64) -> Option<(usize, &Obstacle)> {
        self.obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| o.kind == kind && o.far_x() >= x)
            .min_by(|a, b| a.1.x.total_cmp(&b.1.x))
    }

    /// Rough terrain (10.2): from `start_x` on, segments whose lengths are
    /// drawn uniformly from `segment_m` (shortest, longest) and whose
    /// gradients are drawn uniformly from ±`max_gradient` (a fixed length
    /// draws no number for it).
    pub fn rough(
        rng: &mut impl Rng,
        start_x: f64,
        length_m: f64,
        segment_m: (f64, f64),
        max_gradient: f64,
    ) -> Self {
        let mut obstacles = Vec::new();
        let mut gradient = 0.0;
        let mut x = start_x;
        while x < start_x + length_m {
            let g = rng.random_range(-max_gradient..=max_gradient);
            let width = if segment_m.0 < segment_m.1 {
                rng.random_range(segment_m.0..=segment_m.1)
            } else {
                segment_m.1
            };
            obstacles.push(Obstacle {
                kind: ObstacleKind::Slope,
                x,
                height: g - gradient,
                width,
            });
            gradient = g;
            x += width;
        }
        obstacles.push(Obstacle {
            kind: ObstacleKind::Slope,
            x,
            height: -gradient,
            width: 0.0,
        });
        Terrain { obstacles }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(kind: ObstacleKind, height: f64, width: f64) -> Terrain {
        Terrain {
            obstacles: vec![Obstacle {
                kind,
                x: 0.1,
                height,
                width,
            }],
        }
    }

    #[test]
    fn a_wall_blocks_a_low_foot_from_either_side_but_not_a_high_one() {
        let t = one(ObstacleKind::Wall, 0.01, 123.0);
        assert_eq!(
            t.blocking_face((0.09, 0.005), (0.11, 0.005)),
            Some(ObstacleKind::Wall)
        );
        assert_eq!(
            t.blocking_face((0.13, 0.005), (0.10, 0.005)),
            Some(ObstacleKind::Wall)
        );
        assert_eq!(t.blocking_face((0.09, 0.015), (0.12, 0.015)), None);
        // The width parameter is never read.
        assert_eq!(t.surface(0.105).height, 0.01);
        assert_eq!(t.surface(0.115).height, 0.0);
    }

    #[test]
    fn a_ditch_has_no_ground_and_a_far_wall_that_reaches_down() {
        let t = one(ObstacleKind::Ditch, 0.02, 0.03);
        assert!(!t.surface(0.12).solid);
        assert!(t.surface(0.14).solid);
        assert_eq!(t.blocking_face((0.09, 0.0), (0.11, -0.05)), None);
        assert_eq!(
            t.blocking_face((0.12, -0.05), (0.14, -0.001)),
            Some(ObstacleKind::Ditch)
        );
        assert_eq!(t.blocking_face((0.12, 0.002), (0.14, 0.002)), None);
    }

    #[test]
    fn steps_down_never_block_and_slopes_rise() {
        let t = one(ObstacleKind::Step, -0.01, 0.5);
        assert_eq!(t.blocking_face((0.09, -0.002), (0.11, -0.012)), None);
        let s = one(ObstacleKind::Slope, 0.2, 0.0);
        assert!((s.surface(0.2).height - 0.02).abs() < 1e-12);
    }

    #[test]
    fn rough_terrain_is_continuous_and_ends_flat() {
        let mut rng = crate::base::rng::unit_rng(1, "t", "t", 0);
        let t = Terrain::rough(&mut rng, 0.0, 0.5, (0.02, 0.05), 0.2);
        let (a, b) = (t.surface(0.6).height, t.surface(0.7).height);
        assert!((a - b).abs() < 1e-12);
        for i in 0..100 {
            let x = f64::from(i) * 0.006;
            assert!((t.surface(x).height - t.surface(x + 1e-7).height).abs() < 1e-6);
        }
    }
}
