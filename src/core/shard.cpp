#include "core/shard.hpp"

#include <fmt/format.h>

#include <charconv>
#include <optional>

#include "core/input_error.hpp"

namespace afada {

Shard parse_shard(const std::string& text, const std::string& option) {
  const auto fail = [&] {
    throw InputError(option, 0,
                     fmt::format("'{}' is not a shard: expected I/N with 1 <= I <= N (e.g. 1/4, 1-based)", text));
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) fail();
  Shard s;
  const char* b = text.data();
  const auto r1 = std::from_chars(b, b + slash, s.index);
  const auto r2 = std::from_chars(b + slash + 1, b + text.size(), s.count);
  if (r1.ec != std::errc() || r1.ptr != b + slash || r2.ec != std::errc() || r2.ptr != b + text.size()) fail();
  if (s.index < 1 || s.count < 1 || s.index > s.count) fail();
  return s;
}

bool in_shard(std::size_t trial_index, const Shard& shard) { return trial_index % shard.count == shard.index - 1; }

std::vector<std::size_t> order_shards(const std::vector<ShardLabel>& shards, const std::string& command) {
  std::size_t count = 0;
  std::vector<std::optional<std::size_t>> at;  // at[k]: the position of shard k
  for (std::size_t pos = 0; pos < shards.size(); ++pos) {
    const ShardLabel& s = shards[pos];
    std::size_t index = 0;
    std::size_t n = 0;
    try {
      index = s.shard.at("index").get<std::size_t>();
      n = s.shard.at("count").get<std::size_t>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(s.file, 0, fmt::format("shard: {}", e.what()));
    }
    if (n == 0 || index == 0 || index > n) throw InputError(s.file, 0, "shard: expected 1 <= index <= count");
    if (count == 0) {
      count = n;
      at.assign(n + 1, std::nullopt);
    } else if (n != count) {
      throw InputError(s.file, 0,
                       fmt::format("{} is shard {}/{} but {} is one of {}: not shards of one split", s.dir.string(),
                                   index, n, shards.front().dir.string(), count));
    }
    if (at[index]) {
      throw InputError(s.file, 0,
                       fmt::format("shard {}/{} given twice: {} and {}", index, count, shards[*at[index]].dir.string(),
                                   s.dir.string()));
    }
    at[index] = pos;
  }
  std::vector<std::size_t> order;
  for (std::size_t k = 1; k <= count; ++k) {
    if (!at[k]) {
      throw InputError(command, 0, fmt::format("shard {}/{} is missing: give all {} shard folders", k, count, count));
    }
    order.push_back(*at[k]);
  }
  return order;
}

}  // namespace afada
