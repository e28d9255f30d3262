// Checks of option values shared by the commands, as CLI11 validators: each refuses
// what the option cannot take before any work, and CLI11 puts the option's name in
// front of the message ("--seed: ..."), exit code 2.
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/memory_size.hpp"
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

// Numbers in [lo, hi] separated by commas, "0,0.1,0.2", or nullopt for anything
// else (an empty item included: "0.1,," or ",").
inline std::optional<std::vector<double>> parse_number_list(const std::string& text, double lo, double hi) {
  std::vector<double> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    double v = 0.0;
    if (!CLI::detail::lexical_cast(text.substr(start, comma - start), v) || !std::isfinite(v) || v < lo || v > hi) {
      return std::nullopt;
    }
    out.push_back(v);
    if (comma == text.size()) return out;
    start = comma + 1;
  }
}

inline std::string join_numbers(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + fmt::format("{}", x);
  return s;
}

// A comma list of numbers in [lo, hi] given as one word: an empty item is refused
// by the option's name (as a list of words, CLI11 took the next option, -q say, for
// a value). `set` gets the list; the help shows `shown`, the default.
inline CLI::Option* add_number_list_option(CLI::App* cmd, const std::string& name,
                                           std::function<void(std::vector<double>)> set, const std::string& help,
                                           double lo, double hi, const std::vector<double>& shown) {
  CLI::Option* o = cmd->add_option_function<std::string>(
      name, [set = std::move(set), lo, hi](const std::string& text) { set(*parse_number_list(text, lo, hi)); }, help);
  o->check(CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        return parse_number_list(text, lo, hi)
                   ? std::string()
                   : fmt::format("'{}': expected numbers in [{}, {}] separated by commas, e.g. {},{}", text, lo, hi, lo,
                                 hi);
      },
      ""));
  o->type_name("LIST");
  if (!shown.empty()) o->default_str(join_numbers(shown));
  return o;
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
      ""));
  o->type_name("SEED");
  return o;
}

// --max-memory SIZE: the most the routing's estimated memory may be
// (cells/cell_network.hpp), the machine's memory unless given.
inline CLI::Option* add_memory_option(CLI::App* cmd, MemoryLimit& limit) {
  CLI::Option* o = cmd->add_option_function<std::string>(
      "--max-memory",
      [&limit](const std::string& text) {
        limit.bytes = *parse_memory_size(text);
        limit.given = true;
      },
      "refuse a map whose routing would take more memory than SIZE, estimated before any work: bytes, or with K, "
      "M, G, T (powers of 1000); default: this machine's memory");
  o->check(CLI::Validator(
      [](std::string& text) -> std::string {
        return parse_memory_size(text) ? std::string()
                                       : fmt::format("'{}': expected a size above 0 such as 8G, 512M or 64K", text);
      },
      ""));
  o->type_name("SIZE");
  return o;
}

}  // namespace afada
