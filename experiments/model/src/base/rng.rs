//! Per-unit random number generators.
//!
//! Every unit's generator derives from `(seed, experiment, stage, unit)`
//! only, so a unit computes the same result wherever and whenever it runs.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator every unit of work receives.
pub type UnitRng = ChaCha8Rng;

/// FNV-1a over bytes: a stable (platform- and version-independent) hash.
fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The generator of unit `unit` of stage `experiment/stage` under `seed`.
pub fn unit_rng(seed: u64, experiment: &str, stage: &str, unit: u64) -> UnitRng {
    let mut h = fnv1a(0xcbf2_9ce4_8422_2325, experiment.as_bytes());
    h = fnv1a(h, b"/");
    h = fnv1a(h, stage.as_bytes());
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&h.to_le_bytes());
    key[16..24].copy_from_slice(b"gaitfarm");
    let mut rng = ChaCha8Rng::from_seed(key);
    rng.set_stream(unit);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn units_get_distinct_reproducible_streams() {
        let a: u64 = unit_rng(1, "e", "s", 0).random();
        let b: u64 = unit_rng(1, "e", "s", 1).random();
        let c: u64 = unit_rng(1, "e", "t", 0).random();
        let d: u64 = unit_rng(2, "e", "s", 0).random();
        assert_eq!(a, unit_rng(1, "e", "s", 0).random::<u64>());
        assert!(a != b && a != c && a != d);
    }
}
