// Random streams. One master seed makes a run: every stream is derived from it by
// purpose and index, and the distributions are written here (the standard library's
// are implementation-defined) so a seed gives the same numbers everywhere.
#pragma once

#include <cstdint>
#include <random>

namespace afada {

// What a stream is used for; part of the derivation so streams never overlap.
enum class StreamPurpose : std::uint64_t {
  TimerPhase = 1,
  Channel = 2,
  CorruptState = 3,
  RandomMap = 4,
  MoveJitter = 5,
  CellFailures = 6,
  Reservation = 7,  // the cells' random choice of a neighbour after a refusal
  Vehicle = 8,      // a vehicle's random waits, one stream per vehicle
  Scenario = 9,     // scenario generation (e.g. vehicles drawn from a .scen file)
  Test = 99,
};

// splitmix64 finaliser over (seed, purpose, index).
std::uint64_t derive_seed(std::uint64_t master, StreamPurpose purpose, std::uint64_t index = 0);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  Rng(std::uint64_t master, StreamPurpose purpose, std::uint64_t index = 0)
      : engine_(derive_seed(master, purpose, index)) {}

  std::uint64_t next_u64() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11U) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // Uniform integer in [0, n), n > 0, without modulo bias (rejection sampling).
  std::uint64_t below(std::uint64_t n);
  bool bernoulli(double p) { return p > 0.0 && uniform01() < p; }

 private:
  std::mt19937_64 engine_;  // the engine's output sequence is fixed by the standard
};

}  // namespace afada
