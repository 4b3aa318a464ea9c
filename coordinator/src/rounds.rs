//! Rounds of a stage. A stage that runs in rounds
//! ([`experiments::stage::Stage::repeats`]) is prepared, computed and
//! gathered once per round, until its `again` says no; each round has its
//! own journal, journal header and "gathered" marker. A [`Round`] names one
//! of them, or a whole stage that does not repeat, in every place a human
//! reads it:
//!
//! ```text
//!                  stage that does not repeat   round 3 of one that does
//! label            diagnostics/settled          diagnostics/converge round 3
//! file stem        diagnostics__settled         diagnostics__converge.round-3
//! ```
//!
//! (journals `<stem>.log` and `<stem>.shard-K-of-N.log`, markers
//! `gathered/<stem>`; the stage of a repeating one is also marked
//! `gathered/<experiment>__<stage>` once its last round is gathered, with
//! the number of rounds it took).

use experiments::StageKey;

/// One round of a stage, or a whole stage that does not repeat.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Round {
    pub key: StageKey,
    /// `None`: the stage does not run in rounds. Rounds start at 1.
    pub number: Option<u32>,
}

impl Round {
    /// A stage that does not run in rounds.
    pub fn whole(key: StageKey) -> Round {
        Round { key, number: None }
    }

    /// Round `number` (from 1) of a stage that runs in rounds.
    pub fn nth(key: StageKey, number: u32) -> Round {
        Round {
            key,
            number: Some(number),
        }
    }

    /// `experiment/stage` or `experiment/stage round R`: progress bars,
    /// messages and journal headers.
    pub fn label(&self) -> String {
        match self.number {
            None => self.key.to_string(),
            Some(r) => format!("{} round {r}", self.key),
        }
    }

    /// `experiment__stage` or `experiment__stage.round-R`: journal file
    /// names and markers.
    pub fn stem(&self) -> String {
        let base = stage_stem(&self.key);
        match self.number {
            None => base,
            Some(r) => format!("{base}.round-{r}"),
        }
    }
}

/// `experiment__stage`: the stem of a whole stage's files.
pub fn stage_stem(key: &StageKey) -> String {
    format!("{}__{}", key.experiment, key.stage)
}

/// How `gaitfarm stages` marks a stage that runs in rounds.
pub const MARKER: &str = "rounds: until it converges";

#[cfg(test)]
mod tests {
    use super::*;

    const KEY: StageKey = StageKey {
        experiment: "diagnostics",
        stage: "converge",
    };

    #[test]
    fn rounds_are_named_for_people() {
        assert_eq!(Round::whole(KEY).label(), "diagnostics/converge");
        assert_eq!(Round::whole(KEY).stem(), "diagnostics__converge");
        assert_eq!(Round::nth(KEY, 3).label(), "diagnostics/converge round 3");
        assert_eq!(Round::nth(KEY, 3).stem(), "diagnostics__converge.round-3");
    }
}
