//! What a stage tells its reader beyond the thesis's metrics: the counts
//! behind a rate, the headline numbers of gaitfarm's departures from the
//! thesis, and walks as data: for animation, and drawn as stick-figure
//! strips. All plain data; the coordinator formats and renders it.

use crate::figure::{Figure, Series, SeriesStyle};
use model::{Model, Terrain, Walker};

/// The count behind a rate: `hits` of `of`, both read from the data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Count {
    pub hits: u64,
    pub of: u64,
}

impl Count {
    pub fn new(hits: usize, of: usize) -> Count {
        Count {
            hits: hits as u64,
            of: of as u64,
        }
    }
    /// `hits / of` (NaN when `of` is 0).
    pub fn rate(self) -> f64 {
        if self.of == 0 {
            f64::NAN
        } else {
            self.hits as f64 / self.of as f64
        }
    }
}

/// A headline number of one of gaitfarm's departures from the thesis (its
/// own search, its own controller, a teacher): it has no thesis value.
#[derive(Debug, Clone, PartialEq)]
pub struct Departure {
    pub experiment: &'static str,
    /// The metric key, e.g. `gaitfarm.success_200_steps`.
    pub metric: String,
    /// Whose number it is, in words: "gaitfarm's search `gaitfarm`".
    pub by: String,
    pub measured: f64,
    /// The count behind it when it is a rate.
    pub count: Option<Count>,
}

impl Departure {
    pub fn new(experiment: &'static str, metric: String, by: String, measured: f64) -> Self {
        Departure {
            experiment,
            metric,
            by,
            measured,
            count: None,
        }
    }
    /// A rate: `count.hits / count.of`.
    pub fn rate(experiment: &'static str, metric: String, by: String, count: Count) -> Self {
        Departure {
            count: Some(count),
            ..Departure::new(experiment, metric, by, count.rate())
        }
    }
}

/// A walk as data for an animated view: the biped's joints at every slice.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// A plain file stem, unique in the run, e.g. `step-search-longest`.
    pub name: String,
    /// Caption, naming the thesis figure it animates where there is one.
    pub title: String,
    /// Time between frames, s (one slice).
    pub slice_s: f64,
    /// The ground along the walk in the pitch plane: (x, height) in m, or
    /// (x, None) where there is no ground (a ditch); piecewise linear.
    pub terrain: Vec<(f64, Option<f64>)>,
    pub frames: Vec<Pose>,
}

/// The biped at one slice, in the world frame (x forward, y sideways, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Support foot, support hip, free hip, free foot; m.
    pub joints: [[f64; 3]; 4],
    /// The walker's side (+1 or -1, flips at every support exchange): which
    /// physical leg supports.
    pub side: f64,
    /// Support exchanges so far in the walk.
    pub step: u32,
}

impl Pose {
    pub fn of(model: &Model, w: &Walker, step: u32) -> Pose {
        let k = w.kinematics(model);
        let hip = [
            w.foot[0] + k.hip_x,
            w.foot[1] + w.side * k.hip_y,
            w.foot[2] + k.hip_height,
        ];
        let r2 = 2.0 * model.params().hip_half_width_m;
        let psi = w.state.q[1];
        let free_hip = [
            hip[0],
            hip[1] + w.side * r2 * psi.cos(),
            hip[2] + r2 * psi.sin(),
        ];
        Pose {
            joints: [w.foot, hip, free_hip, w.free_foot_of(&k)],
            side: w.side,
            step,
        }
    }
}

impl Animation {
    /// The animation of `frames` (consecutive slices of one walk; a change
    /// of side is a support exchange), with the ground of `terrain` under
    /// it.
    pub fn of_walk(
        model: &Model,
        terrain: &Terrain,
        name: String,
        title: String,
        frames: &[Walker],
    ) -> Animation {
        let mut step = 0u32;
        let mut side = frames.first().map_or(1.0, |w| w.side);
        let poses: Vec<Pose> = frames
            .iter()
            .map(|w| {
                if w.side != side {
                    side = w.side;
                    step += 1;
                }
                Pose::of(model, w, step)
            })
            .collect();
        let xs = poses.iter().flat_map(|p| p.joints.iter().map(|j| j[0]));
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
        let terrain = if lo <= hi {
            profile(terrain, lo - 0.1, hi + 0.1)
        } else {
            Vec::new()
        };
        Animation {
            name,
            title,
            slice_s: model.params().dt_s,
            terrain,
            frames: poses,
        }
    }
}

/// The ground between `from` and `to`, sampled every millimetre and
/// reduced to the points where it bends, breaks or ends.
pub fn profile(terrain: &Terrain, from: f64, to: f64) -> Vec<(f64, Option<f64>)> {
    let n = ((to - from) / 0.001).ceil().max(1.0) as usize;
    let at = |i: usize| {
        let x = from + (to - from) * i as f64 / n as f64;
        let s = terrain.surface(x);
        (x, s.solid.then_some(s.height))
    };
    let mut out: Vec<(f64, Option<f64>)> = Vec::new();
    for i in 0..=n {
        let p = at(i);
        // Drop the middle of three points on one straight piece of ground.
        if out.len() >= 2 {
            let (a, b) = (out[out.len() - 2], out[out.len() - 1]);
            let straight = match (a.1, b.1, p.1) {
                (Some(ha), Some(hb), Some(hp)) => {
                    let slope = |(x0, h0): (f64, f64), (x1, h1): (f64, f64)| (h1 - h0) / (x1 - x0);
                    (slope((a.0, ha), (b.0, hb)) - slope((b.0, hb), (p.0, hp))).abs() < 1e-9
                }
                (None, None, None) => true,
                _ => false,
            };
            if straight {
                out.pop();
            }
        }
        out.push(p);
    }
    out
}

/// Every slice of executing `commands` again and again from `start` (a
/// posture before its exchange), up to `max` executions: the exchange that
/// starts each execution, then each slice; it stops at the first posture
/// that fails (drawn, so the fall shows) or the first end that cannot start
/// another execution.
pub fn repeated_gait(
    model: &Model,
    terrain: &Terrain,
    start: Walker,
    commands: &[model::Command],
    max: u64,
) -> Vec<Walker> {
    let mut w = start;
    let mut out = vec![w];
    for _ in 0..max {
        if w.can_exchange(model, terrain).is_err() {
            break;
        }
        w = w.exchange(model);
        out.push(w);
        if w.posture_failure(model, terrain).is_some() {
            return out;
        }
        for &u in commands {
            let next = Walker {
                state: model.step(&w.state, u),
                ..w
            };
            out.push(next);
            match w.checked(model, terrain, next) {
                Ok(n) => w = n,
                Err(_) => return out,
            }
        }
    }
    out
}

/// A stick-figure strip (pitch and roll view) of any frames, frames side by
/// side; `figure` names the thesis figure, `apart` the time between frames.
pub fn stick_strip(
    model: &Model,
    frames: &[Walker],
    name: &str,
    figure: &str,
    caption: &str,
    apart: &str,
) -> [Figure; 2] {
    let r2 = 2.0 * model.params().hip_half_width_m;
    let mm = |v: f64| 1000.0 * v;
    let spacing = 80.0;
    let (mut pitch, mut roll) = (Vec::new(), Vec::new());
    for (i, w) in frames.iter().enumerate() {
        let off = spacing * i as f64;
        let (foot, hip, free) = (w.foot, w.hip(model), w.free_foot(model));
        let psi = w.state.q[1];
        let free_hip = [
            hip[0],
            hip[1] + w.side * r2 * psi.cos(),
            hip[2] + r2 * psi.sin(),
        ];
        let x0 = foot[0];
        let y0 = foot[1];
        pitch.push(Series {
            label: String::new(),
            style: SeriesStyle::Line,
            points: [foot, hip, free]
                .iter()
                .map(|p| (off + mm(p[0] - x0), mm(p[2])))
                .collect(),
        });
        roll.push(Series {
            label: String::new(),
            style: SeriesStyle::Line,
            points: [foot, hip, free_hip, free]
                .iter()
                .map(|p| (off + mm(p[1] - y0), mm(p[2])))
                .collect(),
        });
    }
    // The ground under each frame, at its support foot's height.
    let ground = Series {
        label: String::new(),
        style: SeriesStyle::Terrain,
        points: frames
            .iter()
            .enumerate()
            .flat_map(|(i, w)| {
                let off = spacing * i as f64;
                [
                    (off - spacing / 2.0, mm(w.foot[2])),
                    (off + spacing / 2.0, mm(w.foot[2])),
                ]
            })
            .collect(),
    };
    pitch.insert(0, ground.clone());
    roll.insert(0, ground);
    let fig = |view: &str, series: Vec<Series>, across: &str| Figure {
        name: format!("{name}-{view}"),
        title: format!("{figure} ({view} view): {caption}"),
        x_label: format!("{across} (mm; frames {apart}, drawn 80 mm apart)"),
        y_label: "height (mm)".into(),
        series,
    };
    [
        fig("pitch", pitch, "forward"),
        fig("roll", roll, "sideways"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::{BipedState, ModelParams, Obstacle, ObstacleKind};

    #[test]
    fn a_count_gives_its_rate() {
        assert_eq!(Count::new(249, 392).rate(), 249.0 / 392.0);
        assert!(Count::new(0, 0).rate().is_nan());
    }

    #[test]
    fn flat_ground_is_two_points_and_a_wall_adds_its_corners() {
        let flat = profile(&Terrain::flat(), -0.1, 0.5);
        assert_eq!(flat.len(), 2, "{flat:?}");
        assert_eq!(flat[0].1, Some(0.0));
        let wall = Terrain {
            obstacles: vec![Obstacle {
                kind: ObstacleKind::Wall,
                x: 0.2,
                width: 0.05,
                height: 0.03,
            }],
        };
        let p = profile(&wall, 0.0, 0.5);
        assert!(p.iter().any(|q| q.1 == Some(0.03)), "{p:?}");
        assert!(p.len() <= 8, "{p:?}");
    }

    #[test]
    fn poses_put_the_support_foot_on_the_ground_and_count_exchanges() {
        let model = Model::new(ModelParams::default());
        let start = Walker::at_origin(BipedState::at_rest([0.0, 0.0, 0.0, 0.05, -0.05]));
        let frames = [start, start.exchange(&model)];
        let a = Animation::of_walk(&model, &Terrain::flat(), "a".into(), "a".into(), &frames);
        assert_eq!(a.frames.len(), 2);
        assert_eq!(a.frames[0].joints[0], [0.0; 3]);
        assert_eq!(a.frames[0].step, 0);
        assert_eq!(a.frames[1].step, 1);
        // After the exchange the old free foot supports.
        let old_free = a.frames[0].joints[3];
        for (x, y) in a.frames[1].joints[0].iter().zip(old_free) {
            assert!((x - y).abs() < 1e-12);
        }
        // The hip is a leg's length above a vertical support leg's foot.
        let hip_z = a.frames[0].joints[1][2];
        assert!(hip_z > 0.0 && hip_z <= model.params().leg_length_m + 1e-12);
        assert_eq!(a.slice_s, model.params().dt_s);
    }
}
