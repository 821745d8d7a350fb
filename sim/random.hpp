// Random streams: one independent, portable generator per (seed, replication, subject, round),
// so results never depend on thread count or on which other runs share a process.
#pragma once

#include <cstdint>
#include <random>

namespace hrcsim::sim {

/// The generator behind every stream. std::mt19937_64's output sequence and its single-integer
/// seeding are fixed by the C++ standard, so a stream is the same on every platform.
using Rng = std::mt19937_64;

/// Stream for one unit of work. `round` 0 is the subject's own stream (speed factor, model order);
/// rounds 1..R draw that round's cube times. The tuple is hashed into one 64-bit seed by chained
/// SplitMix64 finalizers (Steele, Lea & Flood 2014), whose avalanche makes nearby tuples give
/// unrelated seeds; std::seed_seq would mix as well but cost 40 % of a whole study's run time.
Rng make_stream(std::uint64_t seed, std::uint64_t replication, std::uint64_t subject,
                std::uint64_t round);

/// Log-normal draws with a given median and coefficient of variation (sigma^2 = ln(1 + cv^2)),
/// built once and drawn many times. cv = 0 returns the median without drawing. The normal comes
/// from Boost.Random, whose algorithm (unlike std::normal_distribution's) is the same on every
/// standard library.
class LogNormal {
public:
  LogNormal(double median, double cv);
  double operator()(Rng& rng);

private:
  double median_;
  double sigma_;
};

/// One draw of LogNormal(median, cv).
double draw_lognormal(Rng& rng, double median, double cv);

/// A uniform integer in [0, n) (Boost.Random: portable, unlike std::uniform_int_distribution).
int draw_index(Rng& rng, int n);

} // namespace hrcsim::sim
