#include "parking/capacity_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "core/input_error.hpp"
#include "core/split.hpp"
#include "parking/capacity_plot.hpp"
#include "stats/summary.hpp"

namespace afada::parking {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kHeader =
    "index,lot,rate_per_h,rep,seed,method,backend,rule,arrivals,served_in_window,served_per_h,entered_per_h,queue_mean,"
    "queue_max,"
    "queue_end,queue_slope_per_h,growing,search_mean_s,search_median_s,knots,open_knots,stuck,teleports,gridlocked";
constexpr std::size_t kColumns = 24;
constexpr double kSampleEveryS = 60.0;  // parking_report.hpp's and sumo_native's timeline: one sample a minute

template <typename T>
std::string opt(const std::optional<T>& v) {
  return v ? fmt::format("{}", *v) : std::string();
}

std::string backend_of(const CapacityRunSpec& t, const CapacityParams& p) {
  return t.method == CapacityMethod::Native ? "sumo" : p.backend;
}
std::string rule_of(const CapacityRunSpec& t, const CapacityParams& p) {
  return t.method == CapacityMethod::Native ? "" : p.rule;
}

struct CsvReader {
  const std::string& source;
  int line;
  [[noreturn]] void fail(const std::string& what) const { throw InputError(source, line, what); }
  double number(const std::string& text, const char* column) const {
    double v = 0.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v)) {
      fail(fmt::format("{}: '{}' is not a number", column, text));
    }
    return v;
  }
  std::size_t count(const std::string& text, const char* column) const {
    std::size_t v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size()) {
      fail(fmt::format("{}: '{}' is not a count", column, text));
    }
    return v;
  }
  bool flag(const std::string& text, const char* column) const {
    if (text != "0" && text != "1") fail(fmt::format("{}: '{}', expected 0 or 1", column, text));
    return text == "1";
  }
  std::optional<double> maybe_number(const std::string& text, const char* column) const {
    return text.empty() ? std::nullopt : std::optional<double>(number(text, column));
  }
  std::optional<std::size_t> maybe_count(const std::string& text, const char* column) const {
    return text.empty() ? std::nullopt : std::optional<std::size_t>(count(text, column));
  }
};

// The runs of one lot, method and rate.
struct Cell {
  double rate = 0.0;
  std::vector<const CapacityRow*> runs;
  stats::Summary served, entered, queue_mean, queue_max, search;
  std::size_t growing = 0, gridlocked = 0, knots = 0, stuck = 0, teleports = 0;
};

Cell cell_of(double rate, std::vector<const CapacityRow*> runs) {
  Cell c;
  c.rate = rate;
  c.runs = std::move(runs);
  std::vector<double> served, entered, qmean, qmax, search;
  for (const CapacityRow* r : c.runs) {
    served.push_back(r->served_per_h);
    entered.push_back(r->entered_per_h);
    qmean.push_back(r->queue_mean);
    qmax.push_back(r->queue_max);
    if (r->search_median_s) search.push_back(*r->search_median_s);
    c.growing += r->growing ? 1 : 0;
    c.gridlocked += r->gridlocked ? 1 : 0;
    c.knots += r->knots.value_or(0);
    c.stuck += r->stuck.value_or(0);
    c.teleports += r->teleports.value_or(0);
  }
  c.served = stats::summarize(served);
  c.entered = stats::summarize(entered);
  c.queue_mean = stats::summarize(qmean);
  c.queue_max = stats::summarize(qmax);
  c.search = stats::summarize(search);
  return c;
}

std::string method_label(CapacityMethod m, const CapacityParams& p) {
  switch (m) {
    case CapacityMethod::Afada: return fmt::format("afada single-step ({})", p.rule);
    case CapacityMethod::AfadaMulti: return fmt::format("afada multi-step ({})", p.rule);
    case CapacityMethod::Native: return "SUMO native";
  }
  return "?";
}

std::string lot_name(const std::string& file) { return fs::path(file).stem().string(); }

std::string range_md(const stats::Summary& s, const char* f) {
  if (s.n == 0) return "-";
  if (s.min == s.max) return fmt::format(fmt::runtime(f), s.median);
  return fmt::format(fmt::runtime(std::string(f) + " [" + f + "–" + f + "]"), s.median, s.min, s.max);
}

}  // namespace

std::string runs_csv(const std::vector<CapacityRow>& rows, const CapacityParams& p, bool with_wall) {
  std::string out = std::string(kHeader) + (with_wall ? ",wall_s\n" : "\n");
  for (const CapacityRow& r : rows) {
    const CapacityRunSpec& t = r.spec;
    out +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", t.index, p.lots[t.lot],
                    t.rate_per_h, t.rep, t.seed, to_string(t.method), backend_of(t, p), rule_of(t, p), r.arrivals,
                    r.served_in_window, r.served_per_h, r.entered_per_h, r.queue_mean, r.queue_max, r.queue_end,
                    r.queue_slope_per_h, r.growing ? 1 : 0, opt(r.search_mean_s), opt(r.search_median_s), opt(r.knots),
                    opt(r.open_knots), opt(r.stuck), opt(r.teleports), r.gridlocked ? 1 : 0);
    out += with_wall ? fmt::format(",{}\n", r.wall_s) : "\n";
  }
  return out;
}

std::vector<CapacityRow> parse_runs_csv(const std::string& text, const std::string& source, const CapacityParams& p) {
  const std::vector<CapacityRunSpec> plan = plan_capacity_runs(p);
  std::vector<CapacityRow> rows;
  std::size_t start = 0;
  int line = 0;
  bool with_wall = false;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    const std::string row = text.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
    start = nl == std::string::npos ? text.size() : nl + 1;
    ++line;
    const CsvReader r{source, line};
    if (line == 1) {
      with_wall = row == std::string(kHeader) + ",wall_s";
      if (!with_wall && row != kHeader) r.fail("not the header of a capacity study's runs.csv");
      continue;
    }
    const std::vector<std::string> f = split(row, ',');
    if (f.size() != kColumns + (with_wall ? 1 : 0)) {
      r.fail(fmt::format("{} columns, expected {}", f.size(), kColumns + (with_wall ? 1 : 0)));
    }
    const std::size_t index = r.count(f[0], "index");
    if (index >= plan.size()) r.fail(fmt::format("index {}: this study has runs 0 to {}", index, plan.size() - 1));
    CapacityRow c;
    c.spec = plan[index];
    const CapacityRunSpec& t = c.spec;
    const bool as_planned = f[1] == p.lots[t.lot] && r.number(f[2], "rate_per_h") == t.rate_per_h &&
                            r.count(f[3], "rep") == t.rep && r.count(f[4], "seed") == t.seed &&
                            f[5] == to_string(t.method) && f[6] == backend_of(t, p) && f[7] == rule_of(t, p);
    if (!as_planned)
      r.fail(fmt::format("run {} is not this study's run {} (lot, rate, seed, method or rule)", index, index));
    c.arrivals = r.count(f[8], "arrivals");
    c.served_in_window = r.count(f[9], "served_in_window");
    c.served_per_h = r.number(f[10], "served_per_h");
    c.entered_per_h = r.number(f[11], "entered_per_h");
    c.queue_mean = r.number(f[12], "queue_mean");
    c.queue_max = r.number(f[13], "queue_max");
    c.queue_end = r.number(f[14], "queue_end");
    c.queue_slope_per_h = r.number(f[15], "queue_slope_per_h");
    c.growing = r.flag(f[16], "growing");
    c.search_mean_s = r.maybe_number(f[17], "search_mean_s");
    c.search_median_s = r.maybe_number(f[18], "search_median_s");
    c.knots = r.maybe_count(f[19], "knots");
    c.open_knots = r.maybe_count(f[20], "open_knots");
    c.stuck = r.maybe_count(f[21], "stuck");
    c.teleports = r.maybe_count(f[22], "teleports");
    c.gridlocked = r.flag(f[23], "gridlocked");
    if (with_wall) c.wall_s = r.number(f[24], "wall_s");
    rows.push_back(c);
  }
  if (line == 0) throw InputError(source, 1, "empty: expected the header of a capacity study's runs.csv");
  return rows;
}

ordered_json capacity_parameters(const CapacityParams& p, const std::vector<StudyLot>& lots) {
  ordered_json l = ordered_json::array();
  for (const StudyLot& lot : lots) l.push_back({{"file", lot.file}, {"fnv1a64", lot.fingerprint}});
  ordered_json methods = ordered_json::array();
  for (CapacityMethod m : p.methods) methods.push_back(to_string(m));
  return {{"lots", l},
          {"rates_per_h", p.rates_per_h},
          {"seeds", p.seeds},
          {"first_seed", p.first_seed},
          {"seed_rule", "repetition k (1-based) has seed first_seed + k - 1, for every lot, rate and method"},
          {"methods", methods},
          {"dwell", p.dwell},
          {"hours", p.hours},
          {"drain_s", p.drain_s},
          {"backend", p.backend},
          {"rule", p.rule},
          {"demand", "Poisson arrivals, entries and exits uniform; afada vehicles leave by the exit nearest their bay"},
          {"capacity_rule",
           {{"growth_share", p.capacity_rule.growth_share},
            {"min_queue", p.capacity_rule.min_queue},
            {"min_queue_share", p.capacity_rule.min_queue_share},
            {"backlog_share", p.capacity_rule.backlog_share},
            {"last_part", p.capacity_rule.last_part},
            {"sample_every_s", kSampleEveryS}}},
          {"plan_order", "lot, rate, repetition, method; shard I/N runs the runs with index % N == I - 1"}};
}

CapacityParams capacity_params_from_json(const ordered_json& j, const std::string& source) {
  CapacityParams p;
  try {
    for (const auto& l : j.at("lots")) p.lots.push_back(l.at("file").get<std::string>());
    p.rates_per_h = j.at("rates_per_h").get<std::vector<double>>();
    p.seeds = j.at("seeds").get<std::size_t>();
    p.first_seed = j.at("first_seed").get<std::uint64_t>();
    p.methods.clear();
    for (const auto& m : j.at("methods")) p.methods.push_back(parse_capacity_method(m.get<std::string>(), source));
    p.dwell = j.at("dwell").get<std::string>();
    p.hours = j.at("hours").get<double>();
    p.drain_s = j.at("drain_s").get<double>();
    p.backend = j.at("backend").get<std::string>();
    p.rule = j.at("rule").get<std::string>();
    const auto& r = j.at("capacity_rule");
    p.capacity_rule.growth_share = r.at("growth_share").get<double>();
    p.capacity_rule.min_queue = r.at("min_queue").get<double>();
    p.capacity_rule.min_queue_share = r.at("min_queue_share").get<double>();
    p.capacity_rule.backlog_share = r.at("backlog_share").get<double>();
    p.capacity_rule.last_part = r.at("last_part").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, 0, fmt::format("not the parameters of a capacity study: {}", e.what()));
  }
  check_capacity_params(p);
  return p;
}

namespace {

// One lot and method of a study: its part of capacity.json, its row of the capacity
// table, its rows of the table by rate, and its four curves.
struct MethodSummary {
  ordered_json json;
  std::string capacity_row;
  std::map<double, std::string> rate_rows;
  Curve served, entered, queue, search;
};

std::string rate_row(double rate, CapacityMethod m, const CapacityParams& p, const Cell& c) {
  const bool native = m == CapacityMethod::Native;
  return fmt::format("| {} | {} | {} | {} | {} | {} | {} | {}/{} | {} | {} / {} / {} | {}/{} |\n", rate,
                     method_label(m, p), c.runs.size(), range_md(c.entered, "{:.0f}"), range_md(c.served, "{:.0f}"),
                     range_md(c.queue_mean, "{:.1f}"), range_md(c.queue_max, "{:.0f}"), c.growing, c.runs.size(),
                     range_md(c.search, "{:.0f}"), native ? "-" : std::to_string(c.knots),
                     native ? "-" : std::to_string(c.stuck), native ? std::to_string(c.teleports) : "-", c.gridlocked,
                     c.runs.size());
}

ordered_json rate_json(double rate, const Cell& c) {
  return {{"rate_per_h", rate},
          {"runs", c.runs.size()},
          {"served_per_h", stats::to_json(c.served)},
          {"entered_per_h", stats::to_json(c.entered)},
          {"entry_queue_mean", stats::to_json(c.queue_mean)},
          {"entry_queue_max", stats::to_json(c.queue_max)},
          {"growing_runs", c.growing},
          {"search_median_s", stats::to_json(c.search)},
          {"knots", c.knots},
          {"stuck", c.stuck},
          {"teleports", c.teleports},
          {"gridlocked_runs", c.gridlocked}};
}

MethodSummary summarize_method(std::size_t lot, CapacityMethod m, const CapacityParams& p,
                               const std::map<double, std::vector<const CapacityRow*>>& by_rate) {
  MethodSummary s;
  s.served.label = s.entered.label = s.queue.label = s.search.label =
      p.lots.size() > 1 ? fmt::format("{}: {}", lot_name(p.lots[lot]), method_label(m, p)) : method_label(m, p);
  s.served.dashed = s.entered.dashed = s.queue.dashed = s.search.dashed = m == CapacityMethod::Native;
  ordered_json rates = ordered_json::array();
  std::vector<RunVerdict> verdicts;
  std::map<double, std::pair<double, double>> medians;  // entered, served
  for (const auto& [rate, runs] : by_rate) {
    const Cell c = cell_of(rate, runs);
    for (const CapacityRow* r : runs) verdicts.push_back({rate, r->growing, r->gridlocked});
    medians[rate] = {c.entered.median, c.served.median};
    s.served.points.push_back({rate, c.served.median, c.served.min, c.served.max});
    s.entered.points.push_back({rate, c.entered.median, c.entered.min, c.entered.max});
    s.queue.points.push_back({rate, c.queue_mean.median, c.queue_mean.min, c.queue_mean.max});
    if (c.search.n > 0) s.search.points.push_back({rate, c.search.median, c.search.min, c.search.max});
    rates.push_back(rate_json(rate, c));
    s.rate_rows[rate] = rate_row(rate, m, p, c);
  }
  const CapacityDecision d = decide_capacity(verdicts);
  const auto num = [](const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); };
  s.json = {{"method", to_string(m)},
            {"label", method_label(m, p)},
            {"capacity_per_h", num(d.capacity_per_h)},
            {"reached", d.first_unbounded_per_h.has_value()},
            {"first_unbounded_per_h", num(d.first_unbounded_per_h)},
            {"decided", d.decided},
            {"rates", rates}};
  const std::string cap = !d.capacity_per_h         ? fmt::format("< {}", *d.first_unbounded_per_h)
                          : d.first_unbounded_per_h ? fmt::format("{}", *d.capacity_per_h)
                                                    : fmt::format("≥ {}", *d.capacity_per_h);
  const std::string at = d.capacity_per_h ? fmt::format("{:.0f}, {:.0f}", medians[*d.capacity_per_h].first,
                                                        medians[*d.capacity_per_h].second)
                                          : "-";
  s.capacity_row = fmt::format("| {} | {} | {} | {} | {} |\n", p.lots[lot], method_label(m, p), cap, at, d.decided);
  return s;
}

std::string study_md(const CapacityParams& p, std::size_t runs, const std::string& table, const std::string& details) {
  std::string md = "# afada parking capacity\n\n";
  if (!p.shard.whole()) {
    md += fmt::format("**Shard {}/{}: only its runs; `afada parking capacity-merge` gives the whole study.**\n\n",
                      p.shard.index, p.shard.count);
  }
  md += fmt::format(
      "{} runs: demand {} vehicles/h for {} h (Poisson, dwell {}), {} seeds from {}, afada on {} with rule {}, "
      "drain {} s.\n\n**Rule.** {}\n\n## Capacity\n\n{}",
      runs, fmt::join(p.rates_per_h, ", "), p.hours, p.dwell, p.seeds, p.first_seed, p.backend, p.rule, p.drain_s,
      rule_text(p.capacity_rule), table);
  md +=
      "\n![let in per hour](entered.svg) ![served per hour](served.svg) ![entry queue](queue.svg) ![time to find a "
      "bay](search.svg)\n";
  return md + "\nEach cell: median over the seeds [min–max].\n" + details;
}

}  // namespace

CapacityOutputs capacity_outputs(const ordered_json& parameters, const CapacityParams& p,
                                 const std::vector<CapacityRow>& rows) {
  CapacityOutputs o;
  o.runs_csv = runs_csv(rows, p);
  // (lot, method) -> rate -> runs, in the plan's orders.
  std::map<std::pair<std::size_t, std::size_t>, std::map<double, std::vector<const CapacityRow*>>> groups;
  const auto method_index = [&p](CapacityMethod m) {
    return static_cast<std::size_t>(std::find(p.methods.begin(), p.methods.end(), m) - p.methods.begin());
  };
  for (const CapacityRow& r : rows) groups[{r.spec.lot, method_index(r.spec.method)}][r.spec.rate_per_h].push_back(&r);

  ordered_json lots = ordered_json::array();
  std::string table =
      "| lot | method | capacity, vehicles/h | there: entered/h, served/h (medians) | how it was decided |\n"
      "|---|---|---|---|---|\n";
  std::string details;
  const char* demand = "demand, vehicles per hour";
  CurvePlotSpec served{
      "Served per hour against demand (parked and left within the window)", demand, "served per hour", {}, true};
  CurvePlotSpec entered{"Let in per hour against demand", demand, "entered per hour", {}, true};
  CurvePlotSpec queue{"Entry queue against demand", demand, "vehicles waiting outside (time mean)", {}, false};
  CurvePlotSpec search{
      "Time to find a bay against demand", demand, "time to find a bay, s (median of the run)", {}, false};
  for (std::size_t lot = 0; lot < p.lots.size(); ++lot) {
    ordered_json methods = ordered_json::array();
    details += fmt::format(
        "\n## {}\n\n| demand/h | method | runs | entered/h | served/h | entry queue mean | "
        "entry queue max | growing | time to find a bay, s | knots / stuck / teleports | gridlocked "
        "|\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n",
        p.lots[lot]);
    std::map<double, std::string> by_rate;  // the rows of every method, rate by rate
    for (std::size_t mi = 0; mi < p.methods.size(); ++mi) {
      const auto it = groups.find({lot, mi});
      if (it == groups.end()) continue;
      MethodSummary s = summarize_method(lot, p.methods[mi], p, it->second);
      for (const auto& [rate, text] : s.rate_rows) by_rate[rate] += text;
      methods.push_back(std::move(s.json));
      table += s.capacity_row;
      served.curves.push_back(std::move(s.served));
      entered.curves.push_back(std::move(s.entered));
      queue.curves.push_back(std::move(s.queue));
      search.curves.push_back(std::move(s.search));
    }
    for (const auto& [rate, text] : by_rate) details += text;
    lots.push_back({{"file", p.lots[lot]}, {"methods", methods}});
  }
  o.capacity = {{"command", "afada parking capacity"},
                {"parameters", parameters},
                {"shard", {{"index", p.shard.index}, {"count", p.shard.count}}},
                {"runs", rows.size()},
                {"rule", rule_text(p.capacity_rule)},
                {"statistics", "median, min and max over the seeds' runs; median as src/stats/summary.hpp defines it"},
                {"lots", lots},
                {"note", "wall-clock times are in wall_clock.json, apart: they differ from run to run"}};
  o.capacity_md = study_md(p, rows.size(), table, details);
  o.plots = {{"entered.svg", curve_plot_svg(entered)},
             {"served.svg", curve_plot_svg(served)},
             {"queue.svg", curve_plot_svg(queue)},
             {"search.svg", curve_plot_svg(search)}};
  return o;
}

CapacityShard read_capacity_shard(const fs::path& dir) {
  CapacityShard s;
  s.dir = dir;
  const fs::path json = dir / "capacity.json";
  try {
    s.record = ordered_json::parse(read_input_file(json, "shard's capacity.json"));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(json.string(), 0, fmt::format("not valid JSON: {}", e.what()));
  }
  if (!s.record.is_object() || !s.record.contains("parameters") || !s.record.contains("shard")) {
    throw InputError(json.string(), 0, "not the capacity.json of an afada capacity study (no parameters or shard)");
  }
  CapacityParams p = capacity_params_from_json(s.record["parameters"], json.string());
  const fs::path csv = dir / "runs.csv";
  s.rows = parse_runs_csv(read_input_file(csv, "shard's runs.csv"), csv.string(), p);
  return s;
}

MergedCapacity merge_capacity_shards(const std::vector<CapacityShard>& shards) {
  if (shards.empty()) throw InputError("capacity-merge", 0, "no shard folders given");
  const CapacityShard& first = shards.front();
  std::vector<ShardLabel> labels;
  for (const CapacityShard& s : shards) {
    const std::string name = (s.dir / "capacity.json").string();
    if (s.record["parameters"] != first.record["parameters"]) {
      throw InputError(name, 0,
                       fmt::format("{} and {} are not shards of one study: their parameters differ", first.dir.string(),
                                   s.dir.string()));
    }
    labels.push_back({s.dir, name, s.record.value("shard", nlohmann::ordered_json::object())});
  }
  const std::vector<std::size_t> order = order_shards(labels, "capacity-merge");
  const std::size_t count = order.size();
  std::vector<const CapacityShard*> by_index(count + 1, nullptr);
  for (std::size_t k = 1; k <= count; ++k) by_index[k] = &shards[order[k - 1]];
  MergedCapacity m;
  m.parameters = first.record["parameters"];
  m.params = capacity_params_from_json(m.parameters, (first.dir / "capacity.json").string());
  const std::vector<CapacityRunSpec> plan = plan_capacity_runs(m.params);
  std::vector<const CapacityRow*> found(plan.size(), nullptr);
  for (std::size_t i = 1; i <= count; ++i) {
    const CapacityShard& s = *by_index[i];
    for (const CapacityRow& r : s.rows) {
      const std::string name = (s.dir / "runs.csv").string();
      if (r.spec.index % count != i - 1) {
        throw InputError(name, 0, fmt::format("run {} does not belong to shard {}/{}", r.spec.index, i, count));
      }
      if (found[r.spec.index] != nullptr) {
        throw InputError(name, 0, fmt::format("run {} is there twice", r.spec.index));
      }
      found[r.spec.index] = &r;
    }
  }
  for (std::size_t k = 0; k < plan.size(); ++k) {
    if (found[k] == nullptr) {
      throw InputError("capacity-merge", 0, fmt::format("run {} is missing from shard {}/{}", k, k % count + 1, count));
    }
    m.rows.push_back(*found[k]);
  }
  return m;
}

}  // namespace afada::parking
