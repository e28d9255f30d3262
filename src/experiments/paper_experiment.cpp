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

#include "core/hash.hpp"
#include "core/input_error.hpp"
#include "core/rng.hpp"
#include "core/split.hpp"
#include "core/topology.hpp"
#include "sim/routing_report.hpp"

namespace afada {

namespace {

using nlohmann::ordered_json;

constexpr std::uint64_t kSeedMask = (std::uint64_t{1} << 48U) - 1U;
constexpr const char* kCsvHeader =
    "index,field,q,method,rep,seed,backend,loss,move_time_s,timeout_s,suspect_after_s,done,steps,sim_time_s,warmup_s,"
    "failures,violations,optimal,lost_detour,lost_approach,lost_new_failure,lost_stale,lost_disconnected,lost_other,"
    "wait_s,wait_disconnected_s";
constexpr std::size_t kCsvColumns = 26;


// The shortest decimal that reads back as the same double ("0.05", "1", "50.3").
std::string num(double v) { return fmt::format("{}", v); }

ordered_json position_json(Position p) { return ordered_json::array({p.x, p.y}); }

}  // namespace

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
    FieldScenario f{name, file, fnv1a64_hex(text),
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

}  // namespace afada
