//! Seeded randomness. Every stochastic component takes an explicit seed; trial
//! `i` of an experiment with base seed `s` draws from a stream derived from
//! `(s, i)` only, so results do not depend on thread count or order.
//!
//! The generator is [`Pcg64Mcg`](rand_pcg::Pcg64Mcg): named, portable and
//! stable across platforms and crate versions (unlike `StdRng`).

use rand::SeedableRng;

/// The project's random number generator.
pub type ProjectRng = rand_pcg::Pcg64Mcg;

/// SplitMix64 finaliser: a bijective mix of a 64-bit word.
pub const fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of stream `stream` under base seed `seed`: depends on the pair only.
pub const fn derive_seed(seed: u64, stream: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ splitmix64(stream.wrapping_add(0xD1B5_4A32_D192_ED03)))
}

/// The table of seed streams: each named stream that a run derives from a
/// seed with [`derive_seed`]`(seed, STREAM)`, so that no two uses share a
/// stream. A run's seed is `derive_seed(base, i)` for trial `i`.
///
/// | stream | under | seeds |
/// |---|---|---|
/// | [`TRAIN_STREAM`] | a run's seed | QDWA's training episodes |
/// | [`MEASURED_STREAM`] | a run's seed | the measured episode (global planner, learner) |
/// | [`EXPLORATION_STREAM`] | an episode's seed | QDWA's exploration draws |
/// | [`REPLAN_STREAM`]` + k` | an episode's seed | replan `k`'s global planner |
/// | [`PHASE_STREAM`] | a run's seed | the movers' random phases |
/// | [`BLOCK_STREAM`] | a run's seed | `compare --unknown-blocks`' random blocks |
/// | [`LIDAR_STREAM`] | an episode's seed | the lidar's range noise and dropout |
pub const TRAIN_STREAM: u64 = 0x7EA1_0000;
/// The measured episode's stream under a run's seed (after the training
/// episodes; see the table at [`TRAIN_STREAM`]).
pub const MEASURED_STREAM: u64 = 1 << 32;
/// QDWA's exploration stream under an episode's seed.
pub const EXPLORATION_STREAM: u64 = 0x51_D3A;
/// The first replan's stream under an episode's seed; replan `k` uses
/// `REPLAN_STREAM + k` (wrapping).
pub const REPLAN_STREAM: u64 = 0x5245_504C_0000; // "REPL"
/// The movers' random phases' stream under a run's seed.
pub const PHASE_STREAM: u64 = 0x5048_4153_4553; // "PHASES"
/// The random unknown blocks' stream under a run's seed.
pub const BLOCK_STREAM: u64 = 0x424C_4F43_4B53; // "BLOCKS"
/// The lidar's noise and dropout stream under an episode's seed.
pub const LIDAR_STREAM: u64 = 0x004C_4944_4152; // "LIDAR"

/// A generator seeded from a single seed.
pub fn rng_from_seed(seed: u64) -> ProjectRng {
    ProjectRng::seed_from_u64(seed)
}

/// The generator of stream `stream` under base seed `seed` (trial `i` of an experiment).
pub fn stream_rng(seed: u64, stream: u64) -> ProjectRng {
    rng_from_seed(derive_seed(seed, stream))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a = stream_rng(7, 3).next_u64();
        assert_eq!(a, stream_rng(7, 3).next_u64());
        assert_ne!(a, stream_rng(7, 4).next_u64());
        assert_ne!(a, stream_rng(8, 3).next_u64());
    }

    #[test]
    fn the_named_streams_are_distinct() {
        let mut s = [
            TRAIN_STREAM,
            MEASURED_STREAM,
            EXPLORATION_STREAM,
            REPLAN_STREAM,
            PHASE_STREAM,
            BLOCK_STREAM,
            LIDAR_STREAM,
        ];
        s.sort_unstable();
        assert!(s.windows(2).all(|w| w[0] != w[1]), "{s:?}");
    }
}
