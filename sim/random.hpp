// Random streams: one independent, portable generator per (seed, replication, subject, round),
// so results never depend on thread count or on which other runs share a process.
#pragma once

#include <cstdint>
#include <random>

namespace hrcsim::sim {

/// The generator behind every stream. std::mt19937_64's output sequence is fixed by the C++
/// standard, and so is std::seed_seq's mixing, so a stream is the same on every platform.
using Rng = std::mt19937_64;

/// Stream for one unit of work. `round` 0 is the subject's own stream (speed factor, model order);
/// rounds 1..R draw that round's cube times. Different tuples give statistically independent
/// streams (seed_seq mixes every word into the whole state).
Rng make_stream(std::uint64_t seed, std::uint64_t replication, std::uint64_t subject,
                std::uint64_t round);

/// A log-normal draw with the given median and coefficient of variation (sigma^2 = ln(1 + cv^2)).
/// cv = 0 returns the median without drawing. Uses Boost.Random's distribution, whose algorithm
/// (unlike std::lognormal_distribution's) is the same on every standard library.
double draw_lognormal(Rng& rng, double median, double cv);

/// A uniform integer in [0, n) (Boost.Random: portable, unlike std::uniform_int_distribution).
int draw_index(Rng& rng, int n);

} // namespace hrcsim::sim
