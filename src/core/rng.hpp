// Random streams. One master seed makes a run: every stream is derived from it by
// purpose and index, and the distributions are written here (the standard library's
// are implementation-defined) so a seed gives the same numbers everywhere.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <string_view>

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
  Lifelong = 10,    // a lifelong vehicle's new goals, one stream per vehicle
  Destinations = 11,  // the destinations drawn for restricted tables (afada routing --destinations N)
  Sumo = 12,          // SUMO's own --seed (in the replay too; afada's drivers do not dawdle, sigma 0)
  Test = 99,
};

// The master seeds a user may give, on the command line or in a scenario: whole
// numbers from 0 to 2^63 - 1 in decimal. One parser for all of them, so that the
// same text is taken, or refused in the same words, everywhere.
inline constexpr std::uint64_t kMaxSeed = 9223372036854775807ULL;
// The seed `text` writes, or nullopt unless it is decimal digits only with a value
// of at most kMaxSeed.
std::optional<std::uint64_t> parse_seed(std::string_view text);
// What a refusal says was expected: "a whole number in [0, 9223372036854775807]".
std::string seed_expectation();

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
  // Exponential with the given mean (> 0), by inversion of one uniform01().
  double exponential(double mean);
  // Standard normal by Box-Muller, one of the pair (two uniform01() draws).
  double standard_normal();

 private:
  std::mt19937_64 engine_;  // the engine's output sequence is fixed by the standard
};

}  // namespace afada
