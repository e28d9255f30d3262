#include "experiments/paper_experiment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "core/input_error.hpp"
#include "core/rng.hpp"
#include "core/topology.hpp"
#include "experiments/box_plot.hpp"
#include "experiments/heat_map.hpp"
#include "experiments/routing_report.hpp"
#include "stats/mann_whitney.hpp"

namespace afada {

namespace {

using nlohmann::ordered_json;

constexpr std::uint64_t kSeedMask = (std::uint64_t{1} << 48U) - 1U;
constexpr const char* kCsvHeader =
    "index,field,q,method,rep,seed,backend,loss,move_time_s,timeout_s,suspect_after_s,done,steps,sim_time_s,warmup_s,"
    "failures,violations,optimal,lost_detour,lost_approach,lost_new_failure,lost_stale,lost_disconnected,lost_other,"
    "wait_s,wait_disconnected_s";
constexpr std::size_t kCsvColumns = 26;

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// The shortest decimal that reads back as the same double ("0.05", "1", "50.3").
std::string num(double v) { return fmt::format("{}", v); }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

ordered_json position_json(Position p) { return ordered_json::array({p.x, p.y}); }

}  // namespace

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

std::uint64_t trial_seed(std::uint64_t master, std::string_view field, double q, std::size_t rep) {
  const std::string key = fmt::format("{}/{}/{}", field, num(q), rep);
  return derive_seed(master, StreamPurpose::Scenario, fnv1a64(key)) & kSeedMask;
}

std::vector<TrialSpec> plan_trials(const ExperimentParams& p) {
  std::vector<std::optional<double>> moves;
  for (double m : p.move_times_s) moves.emplace_back(m);
  if (moves.empty()) moves.emplace_back(std::nullopt);
  std::vector<std::optional<double>> timeouts;
  for (double m : p.timeouts_s) timeouts.emplace_back(m);
  if (timeouts.empty()) timeouts.emplace_back(std::nullopt);
  std::vector<TrialSpec> plan;
  for (const std::string& field : p.fields) {
    for (double q : p.qs) {
      for (double loss : p.losses) {
        for (const auto& move : moves) {
          for (const auto& timeout : timeouts) {
            for (double suspect : p.suspect_after_s) {
              for (Controller method : {Controller::Afada, Controller::SelfNav}) {
                for (std::size_t rep = 1; rep <= p.reps; ++rep) {
                  plan.push_back({plan.size(), field, q, loss, move, timeout, suspect, method, rep,
                                  trial_seed(p.master_seed, field, q, rep)});
                }
              }
            }
          }
        }
      }
    }
  }
  return plan;
}

std::vector<std::string> expand_field_sets(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  for (const std::string& n : names) {
    if (n == "paper") {
      out.insert(out.end(), {"simple-loop", "two-bridge", "two-loop"});
    } else if (n == "revisited") {
      out.insert(out.end(), {"simple-loop-revisited", "two-bridge-revisited", "two-loop"});
    } else {
      out.push_back(n);
    }
  }
  return out;
}

std::vector<FieldScenario> load_fields(const ExperimentParams& p) {
  std::vector<FieldScenario> out;
  for (const std::string& name : p.fields) {
    const std::filesystem::path file = p.scenario_dir / ("paper-" + name + ".yaml");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
      std::set<std::string> known;
      for (const auto& e : std::filesystem::directory_iterator(p.scenario_dir, ec)) {
        const std::string f = e.path().filename().string();
        if (f.rfind("paper-", 0) == 0 && e.path().extension() == ".yaml") known.insert(f.substr(6, f.size() - 11));
      }
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError(
          "--fields", 0,
          fmt::format("unknown field '{}': there is no {} (fields in {}: {}; --scenarios names the folder)", name,
                      file.string(), p.scenario_dir.string(), list.empty() ? "none" : list));
    }
    const std::string text = read_input_file(file, "scenario");
    FieldScenario f{name, file, fmt::format("{:016x}", fnv1a64(text)),
                    parse_scenario(text, file.string(), file.parent_path(), p.max_memory)};
    if (!f.scenario.dynamics) {
      throw InputError(file.string(), 0, "the paper's experiment needs `dynamics` (the cells that fail and recover)");
    }
    if (f.scenario.vehicles.empty()) throw InputError(file.string(), 0, "the scenario has no vehicle");
    // Every timeout and suspicion of the sweep must make sense with the field's timing.
    std::vector<std::optional<double>> timeouts(p.timeouts_s.begin(), p.timeouts_s.end());
    if (timeouts.empty()) timeouts.emplace_back(std::nullopt);
    for (const auto& timeout : timeouts) {
      for (double suspect : p.suspect_after_s) {
        CellNetworkParams n = f.scenario.network;
        if (timeout) n.heartbeat_timeout_s = *timeout;
        n.suspect_after_s = suspect;
        if (const auto problem = detection_timing_problem(n)) {
          throw InputError(suspect != 0.0 && problem->rfind("suspect", 0) == 0 ? "--suspect-after" : "--timeout", 0,
                           fmt::format("{} (field {}: heartbeat_s {}, period_s {})", *problem, name,
                                       n.heartbeat_period_s, n.routing_period_s));
        }
      }
    }
    out.push_back(std::move(f));
  }
  return out;
}

Scenario trial_scenario(const Scenario& field, const TrialSpec& t, const ExperimentParams& p) {
  Scenario s = field;
  s.seed = t.seed;
  s.backend = p.backend;
  s.controller = t.method;
  s.duration_s = p.time_limit_s;
  s.dynamics->q = t.q;
  s.network.channel.loss = t.loss;
  s.network.vehicle_link.loss = t.loss;
  if (t.move_time_s) s.world.move_duration_s = *t.move_time_s;
  if (t.timeout_s) s.network.heartbeat_timeout_s = *t.timeout_s;
  s.network.suspect_after_s = t.suspect_after_s;
  if (p.random_choice) s.network.reservation.random_choice = *p.random_choice;
  finalize_scenario(s);  // the seeds and the timing that follow from the above
  return s;
}

TrialResult trial_result(const TrafficRun& run, const TrialSpec& t) {
  TrialResult r;
  r.spec = t;
  r.done = run.all_done();
  double last_s = 0.0;
  for (const VehicleOutcome& o : run.outcomes()) {
    r.steps += o.steps;
    last_s = std::max(last_s, o.done_s.value_or(0.0));
  }
  // Microseconds are plenty and keep the table readable (30.2561, not 30.256099999999996).
  const auto micro = [](double s) { return std::round(s * 1e6) / 1e6; };
  r.sim_time_s = micro(r.done ? last_s : run.end_s());
  r.warmup_s = micro(run.warmup_s());
  if (const FailureProcess* f = run.failures()) {
    r.failures = static_cast<std::size_t>(
        std::count_if(f->history().begin(), f->history().end(), [](const FailureEvent& e) { return e.failed; }));
  }
  r.violations = run.safety().collisions() + run.safety().illegal_moves();
  // The robot's trace against the live map: its moves and the failures, both in
  // scenario time. The paper's task has one robot.
  const Scenario& s = run.scenario();
  if (!s.vehicles.empty()) {
    std::vector<MoveRecord> moves;
    for (const MoveRecord& m : run.moves()) {
      if (m.vehicle.value == 0) moves.push_back(m);
    }
    std::vector<FailureEvent> failures;
    if (const FailureProcess* f = run.failures()) {
      for (FailureEvent e : f->history()) {
        e.t_s -= run.warmup_s();
        failures.push_back(e);
      }
    }
    const VehicleSpec& v = s.vehicles.front();
    r.attribution = attribute_steps(s.map, v.start, v.destinations, moves, failures, r.sim_time_s);
    r.attribution.wait_s = micro(r.attribution.wait_s);
    r.attribution.wait_disconnected_s = micro(r.attribution.wait_disconnected_s);
  }
  return r;
}

TrialResult run_trial(const Scenario& field, const TrialSpec& t, const ExperimentParams& p,
                      const WorldMaker& make_world) {
  Scenario s = trial_scenario(field, t, p);
  TrafficRun::WorldFactory factory;
  if (make_world) factory = make_world(s);
  TrafficRun run(std::move(s), factory);
  run.run();
  return trial_result(run, t);
}

std::vector<TrialResult> run_trials(const std::vector<FieldScenario>& fields, const std::vector<TrialSpec>& trials,
                                    const ExperimentParams& p, unsigned jobs, const WorldMaker& make_world,
                                    const std::function<void(const TrialResult&)>& on_done) {
  std::map<std::string, const Scenario*> by_name;
  for (const FieldScenario& f : fields) by_name[f.name] = &f.scenario;
  std::vector<TrialResult> results(trials.size());
  std::atomic<std::size_t> next{0};
  std::mutex mutex;  // guards `error` and the calls of on_done
  std::exception_ptr error;
  const auto worker = [&] {
    for (std::size_t i = next++; i < trials.size(); i = next++) {
      {
        const std::lock_guard lock(mutex);
        if (error) return;
      }
      try {
        results[i] = run_trial(*by_name.at(trials[i].field), trials[i], p, make_world);
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        return;
      }
      const std::lock_guard lock(mutex);
      if (on_done) on_done(results[i]);
    }
  };
  const std::size_t n = std::clamp<std::size_t>(jobs, 1, std::max<std::size_t>(trials.size(), 1));
  if (n == 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < n; ++k) threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
  }
  if (error) std::rethrow_exception(error);
  return results;
}

// ---- trials.csv -------------------------------------------------------------------

std::string trials_csv(const std::vector<TrialResult>& rows, const std::string& backend) {
  std::string out = std::string(kCsvHeader) + "\n";
  for (const TrialResult& r : rows) {
    const TrialSpec& t = r.spec;
    const StepAttribution& a = r.attribution;
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},", t.index, t.field, num(t.q),
                       controller_name(t.method), t.rep, t.seed, backend, num(t.loss),
                       t.move_time_s ? num(*t.move_time_s) : std::string(),
                       t.timeout_s ? num(*t.timeout_s) : std::string(), num(t.suspect_after_s),
                       r.done ? "true" : "false", r.steps, num(r.sim_time_s), num(r.warmup_s), r.failures,
                       r.violations);
    out += fmt::format("{},{},{},{},{},{},{},{},{}\n", a.optimal_steps, a.detour, a.approach, a.new_failure, a.stale,
                       a.disconnected, a.other, num(a.wait_s), num(a.wait_disconnected_s));
  }
  return out;
}

namespace {

class CsvRow {
 public:
  CsvRow(const std::string& source, int line, std::vector<std::string> cells)
      : source_(source), line_(line), cells_(std::move(cells)) {}

  const std::string& text(std::size_t i) const { return cells_[i]; }
  template <typename T>
  T integer(std::size_t i, const char* what) const {
    T v{};
    const std::string& s = cells_[i];
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) fail(what, "a whole number", s);
    return v;
  }
  double real(std::size_t i, const char* what) const {
    double v = 0;
    const std::string& s = cells_[i];
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) fail(what, "a number", s);
    return v;
  }
  [[noreturn]] void fail(const char* what, const char* expected, const std::string& got) const {
    throw InputError(source_, line_, fmt::format("{}: expected {}, got '{}'", what, expected, got));
  }

 private:
  const std::string& source_;
  int line_;
  std::vector<std::string> cells_;
};

}  // namespace

std::vector<TrialResult> parse_trials_csv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line != kCsvHeader) {
    throw InputError(source, 1, fmt::format("expected the header {}", kCsvHeader));
  }
  std::vector<TrialResult> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    std::vector<std::string> cells = split(line, ',');
    if (cells.size() != kCsvColumns) {
      throw InputError(source, n,
                       fmt::format("expected {} comma-separated values, got {}", kCsvColumns, cells.size()));
    }
    const CsvRow c(source, n, std::move(cells));
    TrialResult r;
    TrialSpec& t = r.spec;
    t.index = c.integer<std::size_t>(0, "index");
    t.field = c.text(1);
    t.q = c.real(2, "q");
    if (c.text(3) == "afada") {
      t.method = Controller::Afada;
    } else if (c.text(3) == "self_nav") {
      t.method = Controller::SelfNav;
    } else {
      c.fail("method", "afada or self_nav", c.text(3));
    }
    t.rep = c.integer<std::size_t>(4, "rep");
    t.seed = c.integer<std::uint64_t>(5, "seed");
    if (c.text(6) != "grid" && c.text(6) != "sumo") c.fail("backend", "grid or sumo", c.text(6));
    t.loss = c.real(7, "loss");
    if (!c.text(8).empty()) t.move_time_s = c.real(8, "move_time_s");
    if (!c.text(9).empty()) t.timeout_s = c.real(9, "timeout_s");
    t.suspect_after_s = c.real(10, "suspect_after_s");
    if (c.text(11) != "true" && c.text(11) != "false") c.fail("done", "true or false", c.text(11));
    r.done = c.text(11) == "true";
    r.steps = c.integer<std::uint64_t>(12, "steps");
    r.sim_time_s = c.real(13, "sim_time_s");
    r.warmup_s = c.real(14, "warmup_s");
    r.failures = c.integer<std::size_t>(15, "failures");
    r.violations = c.integer<std::size_t>(16, "violations");
    StepAttribution& a = r.attribution;
    a.steps = r.steps;
    a.optimal_steps = c.integer<std::uint64_t>(17, "optimal");
    a.detour = c.integer<std::uint64_t>(18, "lost_detour");
    a.approach = c.integer<std::uint64_t>(19, "lost_approach");
    a.new_failure = c.integer<std::uint64_t>(20, "lost_new_failure");
    a.stale = c.integer<std::uint64_t>(21, "lost_stale");
    a.disconnected = c.integer<std::uint64_t>(22, "lost_disconnected");
    a.other = c.integer<std::uint64_t>(23, "lost_other");
    a.wait_s = c.real(24, "wait_s");
    a.wait_disconnected_s = c.real(25, "wait_disconnected_s");
    rows.push_back(std::move(r));
  }
  return rows;
}

// ---- parameters -------------------------------------------------------------------

namespace {

ordered_json channel_json(const ChannelParams& c) {
  return {{"latency_s", c.latency_s}, {"jitter_s", c.latency_jitter_s}, {"duplication", c.duplication}};
}

// What the trials of a field share, from its first trial's scenario (the loss, q,
// seed and move time vary and are listed apart).
ordered_json effective_json(const Scenario& s) {
  const CellNetworkParams& n = s.network;
  const ReservationParams& r = n.reservation;
  return {{"cell_size_m", s.cell_size_m},
          {"warmup", s.warmup_s ? ordered_json(*s.warmup_s) : ordered_json("converged")},
          {"routing",
           {{"period_s", n.routing_period_s},
            {"heartbeat_s", n.heartbeat_period_s},
            {"timeout_s", n.heartbeat_timeout_s},
            {"max_diameter", n.max_diameter != 0 ? n.max_diameter : default_max_diameter(Topology(s.map).diameter())},
            {"recovery", recovery_name(n.recovery)}}},
          {"protocol",
           {{"reservation", r.horizon == 1 ? "single" : "multi"},
            {"horizon", r.horizon},
            {"random_choice", r.random_choice},
            {"tie_break", tie_break_name(r.tie_break)},
            {"push", r.push},
            {"use_window_s", r.timing.use_window_s},
            {"hop_s", r.timing.hop_s},
            {"margin_s", r.timing.margin_s},
            {"reply_timeout_s", r.reply_timeout_s},
            {"release_fallback_s", r.release_fallback_s},
            {"ask_timeout_s", s.vehicle.ask_timeout_s},
            {"retry_wait_s", s.vehicle.retry_wait_s}}},
          {"channel", channel_json(n.channel)},
          {"vehicle_link", channel_json(n.vehicle_link)},
          {"world", {{"jitter_s", s.world.move_jitter_s}, {"slow_cells", s.cell_move_time_s.size()}}}};
}

ordered_json field_json(const FieldScenario& f, const ExperimentParams& p, const WorldMaker& make_world) {
  const Scenario& s = f.scenario;
  ordered_json may_fail = ordered_json::array();
  for (Position c : s.may_fail) may_fail.push_back(position_json(c));
  ordered_json vehicles = ordered_json::array();
  for (const VehicleSpec& v : s.vehicles) {
    ordered_json dest = ordered_json::array();
    for (Position d : v.destinations) dest.push_back(position_json(d));
    vehicles.push_back({{"name", v.name}, {"start", position_json(v.start)}, {"destinations", dest}});
  }
  ordered_json j = {{"name", f.name},
                    {"scenario", f.file.string()},
                    {"scenario_fnv1a64", f.fingerprint},
                    {"map", s.map_file.string()},
                    {"cells", s.map.cell_count()},
                    {"may_fail", may_fail},
                    {"p", s.dynamics->p},
                    {"failure_period_s", s.dynamics->period_s},
                    {"vehicles", vehicles}};
  // The move time the protocol assumes (grid: the trial's move time plus jitter;
  // SUMO: its longest move), per move time of the sweep.
  std::vector<TrialSpec> plan = plan_trials(p);
  ordered_json move_max = ordered_json::array();
  ordered_json effective;
  for (const TrialSpec& t : plan) {
    if (t.field != f.name || t.q != p.qs.front() || t.loss != p.losses.front() || t.method != Controller::Afada ||
        t.rep != 1) {
      continue;
    }
    Scenario trial = trial_scenario(s, t, p);
    if (make_world) make_world(trial);
    move_max.push_back(trial.network.reservation.timing.move_time_max_s);
    if (effective.is_null()) effective = effective_json(trial);
  }
  effective["protocol"]["move_time_max_s"] = move_max;
  j["effective"] = effective;
  return j;
}

}  // namespace

ordered_json parameters_json(const ExperimentParams& p, const std::vector<FieldScenario>& fields,
                             const WorldMaker& make_world) {
  ordered_json j;
  j["backend"] = p.backend;
  j["backend_details"] = p.backend_details;
  ordered_json fj = ordered_json::array();
  for (const FieldScenario& f : fields) fj.push_back(field_json(f, p, make_world));
  j["fields"] = fj;
  j["q"] = p.qs;
  j["loss"] = p.losses;
  j["loss_applies_to"] = {"channel", "vehicle_link"};
  j["move_time_s"] = p.move_times_s;
  j["timeout_s"] = p.timeouts_s;
  j["suspect_after_s"] = p.suspect_after_s;
  j["methods"] = {"afada", "self_nav"};
  j["reps"] = p.reps;
  j["master_seed"] = p.master_seed;
  j["time_limit_s"] = p.time_limit_s;
  j["trial_order"] = "field, q, loss, move_time_s, timeout_s, suspect_after_s, method (afada, self_nav), rep; index from 0";
  j["seed_rule"] =
      "derive_seed(master_seed, Scenario, fnv1a64(\"<field>/<q>/<rep>\")) mod 2^48, the same for both methods";
  j["shard_rule"] = "shard I/N (1-based) runs the trials with index % N == I - 1";
  return j;
}

ExperimentParams params_from_json(const ordered_json& j, const std::string& source) {
  ExperimentParams p;
  try {
    p.backend = j.at("backend").get<std::string>();
    p.backend_details = j.at("backend_details");
    p.fields.clear();
    for (const auto& f : j.at("fields")) p.fields.push_back(f.at("name").get<std::string>());
    p.qs = j.at("q").get<std::vector<double>>();
    p.losses = j.at("loss").get<std::vector<double>>();
    p.move_times_s = j.at("move_time_s").get<std::vector<double>>();
    p.timeouts_s = j.at("timeout_s").get<std::vector<double>>();
    p.suspect_after_s = j.at("suspect_after_s").get<std::vector<double>>();
    p.reps = j.at("reps").get<std::size_t>();
    p.master_seed = j.at("master_seed").get<std::uint64_t>();
    p.time_limit_s = j.at("time_limit_s").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, 0, fmt::format("not the summary of an afada experiment: {}", e.what()));
  }
  return p;
}

// ---- summary -----------------------------------------------------------------------

namespace {

struct Condition {
  std::string field;
  double q = 0.0;
  double loss = 0.0;
  std::optional<double> move_time_s;
  std::optional<double> timeout_s;
  double suspect_after_s = 0.0;
  bool has(const TrialSpec& t) const {
    return t.field == field && t.q == q && t.loss == loss && t.move_time_s == move_time_s &&
           t.timeout_s == timeout_s && t.suspect_after_s == suspect_after_s;
  }
};

std::vector<Condition> conditions_of(const std::vector<TrialSpec>& plan) {
  std::vector<Condition> out;
  for (const TrialSpec& t : plan) {
    if (out.empty() || !out.back().has(t)) {
      out.push_back({t.field, t.q, t.loss, t.move_time_s, t.timeout_s, t.suspect_after_s});
    }
  }
  return out;
}

// Steps of the finished trials, and how many there were in all, of one method.
struct Sample {
  std::vector<double> steps;
  std::vector<StepAttribution> lost;  // of the finished trials, in the same order
  std::size_t trials = 0;
  std::size_t failed() const { return trials - steps.size(); }
};

// The mean steps lost per finished trial, by category (step_attribution.hpp).
struct LostMeans {
  double optimal = 0, detour = 0, approach = 0, new_failure = 0, stale = 0, disconnected = 0, other = 0;
  double wait_s = 0, wait_disconnected_s = 0;
};

LostMeans lost_means(const Sample& s) {
  LostMeans m;
  if (s.lost.empty()) return m;
  for (const StepAttribution& a : s.lost) {
    m.optimal += static_cast<double>(a.optimal_steps);
    m.detour += static_cast<double>(a.detour);
    m.approach += static_cast<double>(a.approach);
    m.new_failure += static_cast<double>(a.new_failure);
    m.stale += static_cast<double>(a.stale);
    m.disconnected += static_cast<double>(a.disconnected);
    m.other += static_cast<double>(a.other);
    m.wait_s += a.wait_s;
    m.wait_disconnected_s += a.wait_disconnected_s;
  }
  const auto n = static_cast<double>(s.lost.size());
  for (double* v : {&m.optimal, &m.detour, &m.approach, &m.new_failure, &m.stale, &m.disconnected, &m.other,
                    &m.wait_s, &m.wait_disconnected_s}) {
    *v /= n;
  }
  return m;
}

ordered_json sample_json(const Sample& s) {
  ordered_json j = {{"trials", s.trials}, {"done", s.steps.size()}, {"failed", s.failed()}};
  if (s.steps.empty()) {
    for (const char* k : {"median", "q1", "q3", "min", "max", "mean"}) j[k] = nullptr;
    return j;
  }
  std::vector<double> v = s.steps;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  j["median"] = quantile_sorted(v, 0.5);
  j["q1"] = quantile_sorted(v, 0.25);
  j["q3"] = quantile_sorted(v, 0.75);
  j["min"] = v.front();
  j["max"] = v.back();
  j["mean"] = sum / static_cast<double>(v.size());
  const LostMeans m = lost_means(s);
  j["lost_mean"] = {{"optimal", m.optimal},
                    {"detour", m.detour},
                    {"approach", m.approach},
                    {"new_failure", m.new_failure},
                    {"stale", m.stale},
                    {"disconnected", m.disconnected},
                    {"other", m.other},
                    {"wait_s", m.wait_s},
                    {"wait_disconnected_s", m.wait_disconnected_s}};
  return j;
}

// The two methods of one rep share a seed, hence a failure process: AFADA's steps
// minus self-nav's, over the reps where both finished.
struct Paired {
  std::size_t pairs = 0;
  std::size_t afada_fewer = 0;
  std::size_t afada_more = 0;
  double mean_difference = 0.0;
};

struct Compared {
  Condition condition;
  Sample afada;
  Sample self_nav;
  Paired paired;
  std::optional<MannWhitneyResult> test;  // when both have finished trials
  // P of a result at least this extreme towards "AFADA takes fewer steps": p / 2 when
  // AFADA's ranks are the lower, else 1 - p / 2 (the null distribution is symmetric).
  double p_one_tailed = 1.0;
};

Compared compare(const Condition& c, const std::vector<TrialResult>& rows) {
  Compared out{c, {}, {}, {}, std::nullopt, 1.0};
  std::map<std::size_t, double> afada_by_rep;
  std::map<std::size_t, double> self_nav_by_rep;
  for (const TrialResult& r : rows) {
    if (!c.has(r.spec)) continue;
    const bool afada = r.spec.method == Controller::Afada;
    Sample& s = afada ? out.afada : out.self_nav;
    ++s.trials;
    if (!r.done) continue;
    s.steps.push_back(static_cast<double>(r.steps));
    s.lost.push_back(r.attribution);
    (afada ? afada_by_rep : self_nav_by_rep)[r.spec.rep] = static_cast<double>(r.steps);
  }
  double sum = 0.0;
  for (const auto& [rep, a] : afada_by_rep) {
    const auto it = self_nav_by_rep.find(rep);
    if (it == self_nav_by_rep.end()) continue;
    ++out.paired.pairs;
    out.paired.afada_fewer += a < it->second ? 1 : 0;
    out.paired.afada_more += a > it->second ? 1 : 0;
    sum += a - it->second;
  }
  if (out.paired.pairs > 0) out.paired.mean_difference = sum / static_cast<double>(out.paired.pairs);
  if (!out.afada.steps.empty() && !out.self_nav.steps.empty()) {
    out.test = mann_whitney_u(out.afada.steps, out.self_nav.steps);
    const double mean = static_cast<double>(out.test->n1 * out.test->n2) / 2.0;
    out.p_one_tailed = out.test->u1 < mean ? out.test->p / 2.0 : 1.0 - out.test->p / 2.0;
  }
  return out;
}

ordered_json compared_json(const Compared& c) {
  ordered_json j = {{"field", c.condition.field},
                    {"q", c.condition.q},
                    {"loss", c.condition.loss},
                    {"move_time_s", c.condition.move_time_s ? ordered_json(*c.condition.move_time_s) : nullptr},
                    {"timeout_s", c.condition.timeout_s ? ordered_json(*c.condition.timeout_s) : nullptr},
                    {"suspect_after_s", c.condition.suspect_after_s},
                    {"afada", sample_json(c.afada)},
                    {"self_nav", sample_json(c.self_nav)},
                    {"paired",
                     {{"pairs", c.paired.pairs},
                      {"afada_fewer", c.paired.afada_fewer},
                      {"afada_more", c.paired.afada_more},
                      {"mean_difference", c.paired.mean_difference}}}};
  if (c.test) {
    const MannWhitneyResult& m = *c.test;
    j["mann_whitney"] = {{"u", m.u},
                         {"u1", m.u1},
                         {"n1", m.n1},
                         {"n2", m.n2},
                         {"z", m.z},
                         {"p", m.p},
                         {"p_one_tailed_afada_fewer", c.p_one_tailed},
                         {"exact", m.exact},
                         {"ties", m.ties}};
  } else {
    j["mann_whitney"] = nullptr;
  }
  return j;
}

std::string cell_or_dash(const std::optional<double>& v, const char* format) {
  return v ? fmt::format(fmt::runtime(format), *v) : std::string("–");
}

std::optional<double> median_of(const Sample& s) {
  if (s.steps.empty()) return std::nullopt;
  std::vector<double> v = s.steps;
  std::sort(v.begin(), v.end());
  return quantile_sorted(v, 0.5);
}

std::string p_text(double p) { return p < 0.001 ? std::string("< 0.001") : fmt::format("{:.3f}", p); }

std::string list_text(const std::vector<double>& v, const char* unit) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + num(x);
  return s + unit;
}

// The columns that tell the conditions apart beyond field and q: those the run sweeps.
struct SweptColumns {
  bool loss = false, move = false, timeout = false, suspect = false;
  explicit SweptColumns(const ExperimentParams& p)
      : loss(p.losses.size() > 1),
        move(p.move_times_s.size() > 1),
        timeout(p.timeouts_s.size() > 1),
        suspect(p.suspect_after_s.size() > 1) {}
  std::string header() const {
    std::string h;
    if (loss) h += " loss |";
    if (move) h += " move time (s) |";
    if (timeout) h += " timeout (s) |";
    if (suspect) h += " suspect after (s) |";
    return h;
  }
  std::string rule_text() const {
    std::string r;
    for (int i = 0; i < loss + move + timeout + suspect; ++i) r += "---|";
    return r;
  }
  std::string cells(const Condition& c) const {
    std::string m;
    if (loss) m += fmt::format(" {} |", num(c.loss));
    if (move) m += fmt::format(" {} |", c.move_time_s ? num(*c.move_time_s) : "–");
    if (timeout) m += fmt::format(" {} |", c.timeout_s ? num(*c.timeout_s) : "–");
    if (suspect) m += fmt::format(" {} |", c.suspect_after_s > 0 ? num(c.suspect_after_s) : "off");
    return m;
  }
};

std::string summary_markdown(const std::string& command, const ExperimentParams& p, const std::vector<Compared>& table,
                             const ordered_json& parameters, std::size_t violations, std::size_t trials) {
  const SweptColumns swept(p);
  std::set<double> ps;
  for (const auto& f : parameters.at("fields")) ps.insert(f.at("p").get<double>());
  std::string md = fmt::format("# afada experiment {}\n\n", command);
  if (!p.shard.whole()) {
    md += fmt::format("**Shard {}/{}: only its trials; `afada experiment merge` gives the whole table.**\n\n",
                      p.shard.index, p.shard.count);
  }
  md += fmt::format(
      "Steps of the robot over its round trips (fewer is better), AFADA (cells guide a map-less robot) against "
      "self-nav (the robot's own map, §V-B), per field and recovery probability q; failure probability p = {} per "
      "second.\n\n",
      ps.size() == 1 ? num(*ps.begin()) : std::string("as each field's scenario says"));
  md += fmt::format(
      "Backend {}; move time {}; message loss {} (cell channel and vehicle link); heartbeat timeout {}; suspicion "
      "{}; {} repetitions per condition and method; master seed {}; time limit {} s: a trial not done by then has "
      "failed.\n\n",
      p.backend, p.move_times_s.empty() ? std::string("SUMO's") : list_text(p.move_times_s, " s per cell"),
      list_text(p.losses, ""), p.timeouts_s.empty() ? std::string("the scenario's") : list_text(p.timeouts_s, " s"),
      list_text(p.suspect_after_s, " s (0: off, the paper's detection)"), p.reps, p.master_seed,
      num(p.time_limit_s));
  md +=
      "n1 and n2 count the finished AFADA and self-nav trials; U and P are the two-tailed Mann–Whitney U test "
      "over them (exact without ties below 50 per sample, else the normal approximation with tie and continuity "
      "corrections); P one-tailed is for \"AFADA takes fewer steps\". Both methods of a repetition share its seed, "
      "hence the failure process: the last column counts the repetitions where AFADA took fewer and more steps "
      "than self-nav, of those both finished.\n\n";
  md += "| field | q |" + swept.header() +
        " AFADA median | self-nav median | U | n1 | n2 | P | P one-tailed | AFADA failed | self-nav failed | AFADA "
        "fewer / more (paired) |\n";
  md += "|---|---|" + swept.rule_text() + "---|---|---|---|---|---|---|---|---|---|\n";
  for (const Compared& c : table) {
    md += fmt::format("| {} | {} |", c.condition.field, num(c.condition.q)) + swept.cells(c.condition);
    const auto u = c.test ? std::optional<double>(c.test->u) : std::nullopt;
    md += fmt::format(" {} | {} | {} | {} | {} | {} | {} | {} of {} | {} of {} | {} / {} of {} |\n",
                      cell_or_dash(median_of(c.afada), "{:g}"), cell_or_dash(median_of(c.self_nav), "{:g}"),
                      cell_or_dash(u, "{:.1f}"), c.afada.steps.size(), c.self_nav.steps.size(),
                      c.test ? p_text(c.test->p) : "–", c.test ? p_text(c.p_one_tailed) : "–", c.afada.failed(),
                      c.afada.trials, c.self_nav.failed(), c.self_nav.trials, c.paired.afada_fewer, c.paired.afada_more,
                      c.paired.pairs);
  }
  md +=
      "\n## Where the steps above the optimum went\n\n"
      "Mean steps per finished trial, from each robot's moves against BFS distances on the whole and on the live "
      "map (experiments/step_attribution.hpp): detour (the way round a failed cell), approach (turning back from "
      "a cell already failed when the robot stepped towards it), new failure (turning back from one that failed "
      "after), stale (a detour for a cell correct again), disconnected (moving while the destination was cut "
      "off), other (no failure explains it: the protocol's random choice, a routing loop). They add up to the "
      "mean steps minus the optimum. Waiting costs no step: its seconds, and those while cut off, are apart.\n\n";
  md += "| field | q |" + swept.header() +
        " method | mean steps | optimum | detour | approach | new failure | stale | disconnected | other | wait (s) "
        "| of which cut off (s) |\n";
  md += "|---|---|" + swept.rule_text() + "---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Compared& c : table) {
    for (const auto& [name, sample] : {std::pair<const char*, const Sample*>{"AFADA", &c.afada},
                                       std::pair<const char*, const Sample*>{"self-nav", &c.self_nav}}) {
      if (sample->steps.empty()) continue;
      double mean = 0;
      for (double v : sample->steps) mean += v;
      mean /= static_cast<double>(sample->steps.size());
      const LostMeans m = lost_means(*sample);
      md += fmt::format("| {} | {} |", c.condition.field, num(c.condition.q)) + swept.cells(c.condition);
      md += fmt::format(" {} | {:.2f} | {:g} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.1f} | {:.1f} |\n",
                        name, mean, m.optimal, m.detour, m.approach, m.new_failure, m.stale, m.disconnected, m.other,
                        m.wait_s, m.wait_disconnected_s);
    }
  }
  md += fmt::format("\nSafety: {} collisions or illegal moves in {} trials.\n", violations, trials);
  return md;
}

std::string plot_of_field(const std::string& field, const ExperimentParams& p, const std::vector<Compared>& table) {
  BoxPlotSpec spec;
  spec.title = fmt::format("{}: steps of the finished trials ({} backend)", field, p.backend);
  spec.y_label = "steps";
  auto note = [](const Sample& s) { return fmt::format("n={}, {} failed", s.steps.size(), s.failed()); };
  for (const Compared& c : table) {
    if (c.condition.field != field) continue;
    std::string label = "q = " + num(c.condition.q);
    if (p.losses.size() > 1) label += ", loss " + num(c.condition.loss);
    if (p.move_times_s.size() > 1 && c.condition.move_time_s) label += ", " + num(*c.condition.move_time_s) + " s";
    if (p.timeouts_s.size() > 1 && c.condition.timeout_s) label += ", timeout " + num(*c.condition.timeout_s);
    if (p.suspect_after_s.size() > 1) {
      label += c.condition.suspect_after_s > 0 ? ", suspect " + num(c.condition.suspect_after_s) : ", paper";
    }
    spec.groups.push_back({label,
                           {{"AFADA", "#4c72b0", c.afada.steps, note(c.afada)},
                            {"self-nav", "#dd8452", c.self_nav.steps, note(c.self_nav)}}});
  }
  return box_plot_svg(spec);
}

// AFADA's advantage (self-nav's median minus AFADA's: above zero AFADA takes fewer
// steps) over move time (columns) and heartbeat timeout (rows), one panel per q
// (and loss and suspicion, when swept).
std::string advantage_map_of_field(const std::string& field, const ExperimentParams& p,
                                   const std::vector<Compared>& table) {
  HeatMapSpec spec;
  spec.title = fmt::format("{}: AFADA's advantage in steps (self-nav median - AFADA median), {} backend", field,
                           p.backend);
  spec.x_label = "move time per cell (s)";
  spec.y_label = "heartbeat timeout (s)";
  spec.legend =
      "blue: AFADA fewer steps, orange: more; first line: median difference (mean paired difference); "
      "second: two-tailed Mann-Whitney P; heavy frame: P < 0.05";
  spec.scale = 4.0;
  std::vector<std::optional<double>> moves(p.move_times_s.begin(), p.move_times_s.end());
  if (moves.empty()) moves.emplace_back(std::nullopt);
  std::vector<std::optional<double>> timeouts(p.timeouts_s.begin(), p.timeouts_s.end());
  if (timeouts.empty()) timeouts.emplace_back(std::nullopt);
  for (double q : p.qs) {
    for (double loss : p.losses) {
      for (double suspect : p.suspect_after_s) {
        HeatPanel panel;
        panel.title = "q = " + num(q);
        if (p.losses.size() > 1) panel.title += ", loss " + num(loss);
        if (p.suspect_after_s.size() > 1) {
          panel.title += suspect > 0 ? ", suspect after " + num(suspect) + " s" : ", paper's detection";
        }
        for (const auto& m : moves) panel.columns.push_back(m ? num(*m) : "SUMO");
        for (const auto& t : timeouts) {
          panel.rows.push_back(t ? num(*t) : "scenario's");
          std::vector<std::optional<HeatCell>> row;
          for (const auto& m : moves) {
            const Condition want{field, q, loss, m, t, suspect};
            const auto it = std::find_if(table.begin(), table.end(), [&](const Compared& c) {
              const Condition& k = c.condition;
              return k.field == want.field && k.q == want.q && k.loss == want.loss &&
                     k.move_time_s == want.move_time_s && k.timeout_s == want.timeout_s &&
                     k.suspect_after_s == want.suspect_after_s;
            });
            const auto a = it != table.end() ? median_of(it->afada) : std::nullopt;
            const auto b = it != table.end() ? median_of(it->self_nav) : std::nullopt;
            if (!a || !b || !it->test) {
              row.emplace_back(std::nullopt);
              continue;
            }
            HeatCell cell;
            cell.value = *b - *a;
            cell.line1 = fmt::format("{:+g} ({:+.1f})", cell.value, -it->paired.mean_difference);
            cell.line2 = "P " + p_text(it->test->p);
            cell.marked = it->test->p < 0.05;
            row.push_back(cell);
          }
          panel.cells.push_back(std::move(row));
        }
        spec.panels.push_back(std::move(panel));
      }
    }
  }
  return heat_map_svg(spec);
}

}  // namespace

ExperimentOutputs experiment_outputs(const ordered_json& parameters, const ExperimentParams& p,
                                     const std::vector<TrialResult>& rows) {
  ExperimentOutputs out;
  out.trials_csv = trials_csv(rows, p.backend);
  std::vector<Compared> table;
  for (const Condition& c : conditions_of(plan_trials(p))) table.push_back(compare(c, rows));
  std::size_t violations = 0;
  Sample all_afada;
  Sample all_self_nav;
  for (const Compared& c : table) {
    all_afada.trials += c.afada.trials;
    all_self_nav.trials += c.self_nav.trials;
    all_afada.steps.insert(all_afada.steps.end(), c.afada.steps.begin(), c.afada.steps.end());
    all_self_nav.steps.insert(all_self_nav.steps.end(), c.self_nav.steps.begin(), c.self_nav.steps.end());
  }
  for (const TrialResult& r : rows) violations += r.violations;
  ordered_json& j = out.summary;
  j["command"] = "experiment " + p.command;
  j["parameters"] = parameters;
  j["shard"] = {{"index", p.shard.index}, {"count", p.shard.count}};
  j["trials"] = rows.size();
  ordered_json conditions = ordered_json::array();
  for (const Compared& c : table) conditions.push_back(compared_json(c));
  j["conditions"] = conditions;
  j["totals"] = {
      {"afada_failed", all_afada.failed()}, {"self_nav_failed", all_self_nav.failed()}, {"violations", violations}};
  out.summary_md = summary_markdown(p.command, p, table, parameters, violations, rows.size());
  for (const std::string& f : p.fields) out.plots.emplace_back("steps-" + f + ".svg", plot_of_field(f, p, table));
  if (p.command == "sensitivity") {
    for (const std::string& f : p.fields) {
      out.plots.emplace_back("advantage-" + f + ".svg", advantage_map_of_field(f, p, table));
    }
  }
  return out;
}

// ---- merge -------------------------------------------------------------------------

namespace {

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
  return fmt::format("trial {} ({}, q {}, loss {}, {}, rep {})", t.index, t.field, num(t.q), num(t.loss),
                     controller_name(t.method), t.rep);
}

}  // namespace

ShardOutput read_shard(const std::filesystem::path& dir) {
  ShardOutput s;
  s.dir = dir;
  const std::filesystem::path summary = dir / "summary.json";
  const std::filesystem::path trials = dir / "trials.csv";
  try {
    s.summary = ordered_json::parse(read_input_file(summary, "summary"));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(summary.string(), 0, fmt::format("not JSON: {}", e.what()));
  }
  if (!s.summary.is_object() || !s.summary.contains("parameters") || !s.summary.contains("shard")) {
    throw InputError(summary.string(), 0, "not the summary of an afada experiment (no parameters or shard)");
  }
  const std::string text = read_input_file(trials, "trials");
  s.rows = parse_trials_csv(text, trials.string());
  const ExperimentParams p = params_from_json(s.summary["parameters"], summary.string());
  if (trials_csv(s.rows, p.backend) != text) {
    throw InputError(trials.string(), 0,
                     fmt::format("does not read back as afada writes it (edited, or not from the {} backend its "
                                 "summary.json names)",
                                 p.backend));
  }
  return s;
}

MergedShards merge_shards(const std::vector<ShardOutput>& shards) {
  if (shards.empty()) throw InputError("merge", 0, "no shard folders given");
  const ShardOutput& first = shards.front();
  const std::string src = (first.dir / "summary.json").string();
  std::vector<const ShardOutput*> by_index;
  std::size_t count = 0;
  for (const ShardOutput& s : shards) {
    const std::string name = (s.dir / "summary.json").string();
    for (const char* key : {"command", "parameters"}) {
      if (auto d =
              first_difference(first.summary.value(key, ordered_json()), s.summary.value(key, ordered_json()), key)) {
        throw InputError(
            "merge", 0,
            fmt::format("{} and {} are not shards of one run: {} differ", first.dir.string(), s.dir.string(), *d));
      }
    }
    std::size_t index = 0;
    std::size_t n = 0;
    try {
      index = s.summary.at("shard").at("index").get<std::size_t>();
      n = s.summary.at("shard").at("count").get<std::size_t>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(name, 0, fmt::format("shard: {}", e.what()));
    }
    if (n == 0 || index == 0 || index > n) throw InputError(name, 0, "shard: expected 1 <= index <= count");
    if (count == 0) {
      count = n;
      by_index.assign(n + 1, nullptr);
    } else if (n != count) {
      throw InputError("merge", 0,
                       fmt::format("{} is shard {}/{} but {} is one of {}: not shards of one split", s.dir.string(),
                                   index, n, first.dir.string(), count));
    }
    if (by_index[index] != nullptr) {
      throw InputError("merge", 0,
                       fmt::format("shard {}/{} given twice: {} and {}", index, count, by_index[index]->dir.string(),
                                   s.dir.string()));
    }
    by_index[index] = &s;
  }
  for (std::size_t i = 1; i <= count; ++i) {
    if (by_index[i] == nullptr) {
      throw InputError("merge", 0, fmt::format("shard {}/{} is missing: give all {} shard folders", i, count, count));
    }
  }
  MergedShards m;
  m.parameters = first.summary.at("parameters");
  m.params = params_from_json(m.parameters, src);
  m.params.command = first.summary.value("command", std::string("experiment paper")).substr(11);
  const std::vector<TrialSpec> plan = plan_trials(m.params);
  std::vector<const TrialResult*> found(plan.size(), nullptr);
  std::vector<const ShardOutput*> found_in(plan.size(), nullptr);
  m.shards_wall_clock = ordered_json::array();
  for (std::size_t i = 1; i <= count; ++i) {
    const ShardOutput& s = *by_index[i];
    m.shards_wall_clock.push_back(s.summary.value("wall_clock", ordered_json()));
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
