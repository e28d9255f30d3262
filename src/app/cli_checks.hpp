// Checks of option values shared by the commands, as CLI11 validators: each refuses
// what the option cannot take before any work, and CLI11 puts the option's name in
// front of the message ("--seed: ..."), exit code 2.
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include "core/rng.hpp"

namespace afada {

// A number in [lo, hi]: unlike CLI::Range, which lets nan through (every
// comparison with it is false), and reads "inf" as a number.
inline CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || v < lo || v > hi) {
          return fmt::format("'{}': expected a number in [{}, {}]", text, lo, hi);
        }
        return {};
      },
      fmt::format("FLOAT in [{} - {}]", lo, hi));
}

// A master seed, read by the one parser of core/rng.hpp (as a scenario's `seed:`);
// `set` gets it.
inline CLI::Option* add_seed_option(CLI::App* cmd, const std::string& name, std::function<void(std::uint64_t)> set,
                                    const std::string& help) {
  CLI::Option* o = cmd->add_option_function<std::string>(
      name, [set = std::move(set)](const std::string& text) { set(*parse_seed(text)); }, help);
  o->check(CLI::Validator(
      [](std::string& text) -> std::string {
        return parse_seed(text) ? std::string() : fmt::format("'{}': expected {}", text, seed_expectation());
      },
      "SEED"));
  return o;
}

}  // namespace afada
