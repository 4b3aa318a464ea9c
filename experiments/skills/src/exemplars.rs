//! Chapter 8's successful crossings as exemplars for chapter 9: each one's
//! terrain, start, commands and the states it passed through, written to
//! the run directory as `exemplars.toml`.

use serde::{Deserialize, Serialize};

use model::{Terrain, Walker};

/// The version of `exemplars.toml` this build writes and reads.
pub const EXEMPLARS_FORMAT: u32 = 1;

/// The exemplars' file in a run directory.
pub const EXEMPLARS_FILE: &str = "exemplars.toml";

/// One executed step of a crossing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct ExemplarStep {
    /// Its codes as the thesis prints them, `(9.7.3, ...)`; `teacher` for
    /// a step of chapter 9's teacher (planned by its search, no codes).
    pub gait: String,
    /// The repertoire gait it was derived from (0: the pair's first; 0 for
    /// the teacher's steps, which derive from none).
    pub origin: u64,
    /// The modifications that made it, in order (thesis notation).
    pub modifications: Vec<String>,
    /// Torques u1, u2, u3 per slice, N m.
    pub commands: Vec<[f64; 3]>,
    /// The walker right after the exchange, then after each slice (world
    /// frame: support foot position and side).
    pub states: Vec<Walker>,
}

/// One successful crossing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Exemplar {
    /// `<case>/<obstacle>`, e.g. `strong-no-training/fence-8mm`.
    pub name: String,
    pub case: String,
    /// The obstacle in words, e.g. `fence 8 mm`.
    pub obstacle: String,
    pub terrain: Terrain,
    /// A foot is across when it stands beyond this world x, m.
    pub beyond_x_m: f64,
    /// The walker before the first step's exchange.
    pub start: Walker,
    #[serde(rename = "step")]
    pub steps: Vec<ExemplarStep>,
}

/// Every exemplar of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct ExemplarLibrary {
    pub format: u32,
    /// The time slice each command is held, s.
    pub slice_s: f64,
    #[serde(default, rename = "exemplar")]
    pub exemplars: Vec<Exemplar>,
}

/// Why `exemplars.toml` did not load: where (a byte range) and what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExemplarsError {
    pub span: Option<std::ops::Range<usize>>,
    pub message: String,
}

impl std::fmt::Display for ExemplarsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl ExemplarLibrary {
    pub fn new(slice_s: f64, exemplars: Vec<Exemplar>) -> Self {
        ExemplarLibrary {
            format: EXEMPLARS_FORMAT,
            slice_s,
            exemplars,
        }
    }

    /// Chapter 8's `exemplars.toml`.
    pub fn to_toml(&self) -> String {
        self.to_toml_headed(
            "# gaitfarm's exemplars (thesis chapter 8, for chapter 9): every crossing that got both\n\
             # feet beyond its obstacle. Each step is a gait (codes as the thesis prints them, the\n\
             # torques u1, u2, u3 in N m per 0.04 s slice) and the walkers it passed through (angles\n\
             # in rad, rates in rad/s, support foot in m). List them with `gaitfarm exemplars show DIR`.\n",
        )
    }

    /// The library as TOML under a comment `header` (its lines start with #).
    pub fn to_toml_headed(&self, header: &str) -> String {
        let body = toml::to_string(self).expect("exemplars are plain data");
        format!("{header}{body}")
    }

    /// Parses `exemplars.toml` and checks that every step has one state
    /// more than it has commands.
    pub fn from_toml(text: &str) -> Result<Self, ExemplarsError> {
        let lib: ExemplarLibrary = toml::from_str(text).map_err(|e| ExemplarsError {
            span: e.span(),
            message: e.message().to_owned(),
        })?;
        let line_start = |key: &str| {
            text.match_indices(key)
                .map(|(i, _)| i)
                .find(|&i| i == 0 || text[..i].ends_with('\n'))
                .map(|i| i..i + key.len())
        };
        if lib.format != EXEMPLARS_FORMAT {
            return Err(ExemplarsError {
                span: line_start("format"),
                message: format!(
                    "format {} is not the format {EXEMPLARS_FORMAT} this build reads",
                    lib.format
                ),
            });
        }
        for x in &lib.exemplars {
            for (k, s) in x.steps.iter().enumerate() {
                if s.states.len() != s.commands.len() + 1 {
                    return Err(ExemplarsError {
                        span: line_start(&format!("name = {:?}", x.name)),
                        message: format!(
                            "exemplar `{}` step {k}: {} states for {} commands (one more state than commands expected)",
                            x.name,
                            s.states.len(),
                            s.commands.len()
                        ),
                    });
                }
            }
        }
        Ok(lib)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::{BipedState, Obstacle, ObstacleKind};

    pub fn sample() -> ExemplarLibrary {
        let w = Walker::at_origin(BipedState::at_rest([0.05, 0.1, 0.03, 0.1, -0.1]));
        ExemplarLibrary::new(
            0.04,
            vec![Exemplar {
                name: "strong-no-training/fence-2mm".into(),
                case: "strong-no-training".into(),
                obstacle: "fence 2 mm".into(),
                terrain: Terrain {
                    obstacles: vec![Obstacle {
                        kind: ObstacleKind::Wall,
                        x: 0.1 + 0.2,
                        height: 0.002,
                        width: 0.0,
                    }],
                },
                beyond_x_m: 0.31,
                start: w,
                steps: vec![ExemplarStep {
                    gait: "(9.7.3)".into(),
                    origin: 0,
                    modifications: vec!["add(G,1)".into()],
                    commands: vec![[0.1, 0.7, 1.0 / 3.0]],
                    states: vec![w, w],
                }],
            }],
        )
    }

    #[test]
    fn exemplars_round_trip_through_their_file_and_bad_ones_are_located() {
        let lib = sample();
        let text = lib.to_toml();
        assert_eq!(ExemplarLibrary::from_toml(&text).unwrap(), lib);
        let e = ExemplarLibrary::from_toml(&text.replace("format = 1", "format = 7")).unwrap_err();
        assert!(e.message.contains("format 7") && e.span.is_some(), "{e}");
        let mut short = lib.clone();
        short.exemplars[0].steps[0].states.pop();
        let e = ExemplarLibrary::from_toml(&short.to_toml()).unwrap_err();
        assert!(e.message.contains("1 states for 1 commands"), "{e}");
        assert!(e.span.is_some());
    }
}
