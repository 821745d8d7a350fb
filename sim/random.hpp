// Random streams: one independent, portable generator per (seed, replication, subject, round),
// so results never depend on thread count or on which other runs share a process.
#pragma once

#include <cstdint>
#include <span>

#include <Random123/conventional/Engine.hpp>
#include <Random123/philox.h>

namespace hrcsim::sim {

/// The generator behind every stream: Philox4x64-10 (Salmon, Moraes, Dror & Shaw, SC'11; the
/// Random123 library), a counter-based generator. Its output is a fixed function of (key,
/// counter), the same on every platform, and starting a stream costs nothing: no state to fill,
/// which matters when a study starts one for each of its tens of thousands of subject-rounds.
using Rng = r123::Engine<r123::Philox4x64>;

/// Stream for one unit of work. `round` 0 is the subject's own stream (speed factor, model order);
/// rounds 1..R draw that round's cube times. The key is (seed, a fixed tag), the counter's upper
/// three words are (round, subject, replication) and its lowest word counts the draws: distinct
/// tuples are disjoint blocks of one keyed permutation, so streams can never overlap (each has
/// 2^64 blocks of 4 draws) and no hashing is needed to keep nearby tuples apart.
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
  /// out.size() draws in a row: the same values as that many calls, without a call each.
  void fill(Rng& rng, std::span<double> out) const;

private:
  double median_;
  double sigma_;
};

/// One draw of LogNormal(median, cv).
double draw_lognormal(Rng& rng, double median, double cv);

/// A uniform integer in [0, n) (Boost.Random: portable, unlike std::uniform_int_distribution).
int draw_index(Rng& rng, int n);

} // namespace hrcsim::sim
