#include "experiments/paper_merge.hpp"

#include <fmt/format.h>

#include <optional>
#include <string>

#include "core/input_error.hpp"

namespace afada {

namespace {

using nlohmann::ordered_json;

// The first place where two JSON values differ, as a dotted path ("" when equal).
std::optional<std::string> first_difference(const ordered_json& a, const ordered_json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      if (!b.contains(k)) return path + "." + k;
      if (auto d = first_difference(v, b.at(k), path + "." + k)) return d;
    }
    for (const auto& [k, v] : b.items()) {
      if (!a.contains(k)) return path + "." + k;
    }
    return std::nullopt;
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (auto d = first_difference(a[i], b[i], fmt::format("{}[{}]", path, i))) return d;
    }
    return std::nullopt;
  }
  if (a != b) return path;
  return std::nullopt;
}

bool same_spec(const TrialSpec& a, const TrialSpec& b) {
  return a.index == b.index && a.field == b.field && a.q == b.q && a.loss == b.loss && a.move_time_s == b.move_time_s &&
         a.timeout_s == b.timeout_s && a.suspect_after_s == b.suspect_after_s &&
         a.method == b.method && a.rep == b.rep && a.seed == b.seed;
}

std::string describe(const TrialSpec& t) {
  // {} writes a double as the shortest decimal that reads back exactly ("0.05").
  return fmt::format("trial {} ({}, q {}, loss {}, {}, rep {})", t.index, t.field, t.q, t.loss,
                     controller_name(t.method), t.rep);
}

}  // namespace

ShardOutput read_shard(const std::filesystem::path& dir) {
  ShardOutput s;
  s.dir = dir;
  const std::filesystem::path summary = dir / "summary.json";
  const std::filesystem::path trials = dir / "trials.csv";
  try {
    s.record = ordered_json::parse(read_input_file(summary, "summary"));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(summary.string(), 0, fmt::format("not JSON: {}", e.what()));
  }
  if (!s.record.is_object() || !s.record.contains("parameters") || !s.record.contains("shard")) {
    throw InputError(summary.string(), 0, "not the summary of an afada experiment (no parameters or shard)");
  }
  const std::string text = read_input_file(trials, "trials");
  s.rows = parse_trials_csv(text, trials.string());
  const ExperimentParams p = params_from_json(s.record["parameters"], summary.string());
  if (trials_csv(s.rows, p.backend) != text) {
    throw InputError(trials.string(), 0,
                     fmt::format("does not read back as afada writes it (edited, or not from the {} backend its "
                                 "summary.json names)",
                                 p.backend));
  }
  return s;
}

namespace {

// The shards' labels, once each has the first one's command and parameters.
std::vector<ShardLabel> labels_of_one_run(const std::vector<ShardOutput>& shards) {
  const ShardOutput& first = shards.front();
  std::vector<ShardLabel> labels;
  for (const ShardOutput& s : shards) {
    for (const char* key : {"command", "parameters"}) {
      if (auto d =
              first_difference(first.record.value(key, ordered_json()), s.record.value(key, ordered_json()), key)) {
        throw InputError(
            "merge", 0,
            fmt::format("{} and {} are not shards of one run: {} differ", first.dir.string(), s.dir.string(), *d));
      }
    }
    labels.push_back({s.dir, (s.dir / "summary.json").string(), s.record.value("shard", ordered_json::object())});
  }
  return labels;
}

}  // namespace

MergedShards merge_shards(const std::vector<ShardOutput>& shards) {
  if (shards.empty()) throw InputError("merge", 0, "no shard folders given");
  const ShardOutput& first = shards.front();
  const std::string src = (first.dir / "summary.json").string();
  const std::vector<std::size_t> order = order_shards(labels_of_one_run(shards), "merge");
  const std::size_t count = order.size();
  std::vector<const ShardOutput*> by_index(count + 1, nullptr);
  for (std::size_t k = 1; k <= count; ++k) by_index[k] = &shards[order[k - 1]];
  MergedShards m;
  m.parameters = first.record.at("parameters");
  m.params = params_from_json(m.parameters, src);
  // get_ref, not value(): the same type_error for a command that is no string, and
  // no false -Wnull-dereference from GCC's inlining of value() into this function.
  const auto command = first.record.find("command");
  m.params.command =
      (command == first.record.end() ? std::string("experiment paper") : command->get_ref<const std::string&>())
          .substr(11);
  const std::vector<TrialSpec> plan = plan_trials(m.params);
  std::vector<const TrialResult*> found(plan.size(), nullptr);
  std::vector<const ShardOutput*> found_in(plan.size(), nullptr);
  m.shards_wall_clock = ordered_json::array();
  for (std::size_t i = 1; i <= count; ++i) {
    const ShardOutput& s = *by_index[i];
    m.shards_wall_clock.push_back(s.record.value("wall_clock", ordered_json()));
    const std::string csv = (s.dir / "trials.csv").string();
    for (const TrialResult& r : s.rows) {
      const std::size_t k = r.spec.index;
      if (k >= plan.size() || !same_spec(r.spec, plan[k])) {
        throw InputError(csv, 0,
                         fmt::format("trial {} is not the plan's {}", k,
                                     k < plan.size() ? describe(plan[k]) : std::string("(beyond its end)")));
      }
      if (!in_shard(k, {i, count})) {
        throw InputError(csv, 0, fmt::format("{} does not belong to shard {}/{}", describe(plan[k]), i, count));
      }
      if (found[k] != nullptr) {
        throw InputError("merge", 0,
                         fmt::format("{} appears twice, in {} and {}", describe(plan[k]), found_in[k]->dir.string(),
                                     s.dir.string()));
      }
      found[k] = &r;
      found_in[k] = &s;
    }
  }
  for (std::size_t k = 0; k < plan.size(); ++k) {
    if (found[k] == nullptr) {
      const std::size_t shard = k % count + 1;
      throw InputError("merge", 0,
                       fmt::format("{} is missing from shard {}/{} ({})", describe(plan[k]), shard, count,
                                   by_index[shard]->dir.string()));
    }
    m.rows.push_back(*found[k]);
  }
  return m;
}

}  // namespace afada
