// The project's one random number generator: splitmix64 (Steele, Lea and Flood, "Fast
// splittable pseudorandom number generators", OOPSLA 2014). Its sequence is the same on every
// platform and compiler, so seeded runs are byte-identical; streams are seeded per work item
// (patch, pixel, sample), never per thread.
#pragma once

#include <cstdint>

namespace dmesh {

struct SplitMix64 {
    static constexpr uint64_t kGolden = 0x9E3779B97F4A7C15ull;  ///< the state increment

    uint64_t state = 0;

    /// The output function: a bijective mix of 64 bits.
    static constexpr uint64_t mix(uint64_t z) {
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }

    /// A stream keyed by a seed and up to two indices (a work item): the state is
    /// seed * golden ^ a * c1 ^ b * c2.
    static SplitMix64 stream(uint64_t seed, uint64_t a, uint64_t b = 0) {
        return {seed * kGolden ^ (a * 0xD1B54A32D192ED03ull) ^ (b * 0xBF58476D1CE4E5B9ull)};
    }

    uint64_t next() { return mix(state += kGolden); }

    /// Uniform in [0, 1) with 53 random bits.
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

}  // namespace dmesh
