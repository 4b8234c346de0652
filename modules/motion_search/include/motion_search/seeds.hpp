#pragma once
// Every random choice of an index build and an evaluation derives from one user seed
// (IndexSettings::forest.seed, `--seed`). Each use has its own named derivation, so the streams of
// random numbers are distinct, reproducible, and found in one place.

#include <cstddef>
#include <cstdint>

namespace motion_search {

/// The build's own generator (the sensor copies' yaw draws): the seed mixed with the golden ratio.
inline std::uint64_t build_rng_seed(std::uint64_t seed) { return seed ^ 0x9e3779b97f4a7c15ull; }

/// Simulated-sensor copy `copy` of database clip `clip`.
inline std::uint64_t sensor_copy_seed(std::uint64_t seed, std::size_t clip, int copy) {
  return seed * 1000003ull + std::uint64_t(clip) * 131ull + std::uint64_t(copy);
}

/// The stand-in protocol's sensor pass over clip `clip` (eval_real).
inline std::uint64_t stand_in_seed(std::uint64_t seed, std::size_t clip) { return seed * 7919ull + std::uint64_t(clip); }

/// Salt of each tree's seed sequence {seed low, seed high, tree, salt}: a tree's generator
/// depends only on (seed, tree), so the forest is the same for any thread count.
inline constexpr std::uint32_t kTreeSeedSalt = 0x5eedu;

}  // namespace motion_search
