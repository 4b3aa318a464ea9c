//! A stable split of a stage's units into shards: shard `K` of `N` holds
//! the units `u` with `u % N == K`. Interleaving (rather than contiguous
//! ranges) spreads units whose cost grows with their index evenly.

use std::fmt;
use std::str::FromStr;

/// The most shards a stage may be split into.
pub const MAX_SHARDS: u64 = 100_000;

/// Shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    pub fn contains(self, unit: u64) -> bool {
        unit % self.count == self.index
    }

    /// The units of `0..units` in this shard, ascending.
    pub fn units(self, units: u64) -> impl Iterator<Item = u64> {
        (self.index..units).step_by(self.count as usize)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A `--shard` that is not `K/N` with `0 <= K < N <= MAX_SHARDS`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("shard `{0}`: expected K/N with 0 <= K < N <= {MAX_SHARDS}, e.g. 0/4")]
pub struct BadShard(pub String);

impl FromStr for Shard {
    type Err = BadShard;
    fn from_str(s: &str) -> Result<Shard, BadShard> {
        let bad = || BadShard(s.to_owned());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u64, u64) =
            (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_unit_exactly_once() {
        for count in 1..6 {
            let mut seen = vec![0; 23];
            for index in 0..count {
                let s = Shard { index, count };
                for u in s.units(23) {
                    assert!(s.contains(u));
                    seen[u as usize] += 1;
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{count}: {seen:?}");
        }
    }

    #[test]
    fn shard_syntax_is_k_of_n() {
        assert_eq!("2/3".parse(), Ok(Shard { index: 2, count: 3 }));
        for bad in ["3/3", "0/0", "1", "a/2", "-1/2", "0/100001", "1/2/3"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
