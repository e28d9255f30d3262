// The summary of the paper's experiment (experiments/paper_experiment.hpp): the
// table per condition (medians, Mann-Whitney U, paired counts, the steps lost by
// cause), summary.md, the box plots and, for `sensitivity`, the heat maps.
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>

#include "experiments/heat_map.hpp"
#include "experiments/paper_experiment.hpp"
#include "stats/box_plot.hpp"
#include "stats/mann_whitney.hpp"
#include "stats/wilcoxon_signed_rank.hpp"
#include "stats/summary.hpp"

namespace afada {

namespace {

using nlohmann::ordered_json;

// The shortest decimal that reads back as the same double (as trials.csv writes them).
std::string num(double v) { return fmt::format("{}", v); }

}  // namespace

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
  const stats::Summary t = stats::summarize(s.steps);
  j["median"] = t.median;
  j["q1"] = t.q1;
  j["q3"] = t.q3;
  j["min"] = t.min;
  j["max"] = t.max;
  j["mean"] = t.mean;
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
  // The signed-rank test of the differences (the pairing takes out the failures both
  // met), and its P towards "AFADA takes fewer steps".
  std::optional<SignedRankResult> test;
  double p_one_tailed = 1.0;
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
  std::vector<double> differences;
  for (const auto& [rep, a] : afada_by_rep) {
    const auto it = self_nav_by_rep.find(rep);
    if (it == self_nav_by_rep.end()) continue;
    ++out.paired.pairs;
    out.paired.afada_fewer += a < it->second ? 1 : 0;
    out.paired.afada_more += a > it->second ? 1 : 0;
    sum += a - it->second;
    differences.push_back(a - it->second);
  }
  if (out.paired.pairs > 0) {
    out.paired.mean_difference = sum / static_cast<double>(out.paired.pairs);
    out.paired.test = wilcoxon_signed_rank(differences);
    out.paired.p_one_tailed = signed_rank_p_lower(*out.paired.test);
  }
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
                      {"mean_difference", c.paired.mean_difference},
                      {"wilcoxon_signed_rank", c.paired.test ? ordered_json{{"w_plus", c.paired.test->w_plus},
                                                                             {"n", c.paired.test->n},
                                                                             {"zeros", c.paired.test->zeros},
                                                                             {"z", c.paired.test->z},
                                                                             {"p", c.paired.test->p},
                                                                             {"p_one_tailed_afada_fewer",
                                                                              c.paired.p_one_tailed},
                                                                             {"exact", c.paired.test->exact}}
                                                                : ordered_json(nullptr)}}}};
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
  return stats::median(s.steps);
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
      "hence the failure process: the paired columns count the repetitions where AFADA took fewer and more steps "
      "than self-nav, of those both finished, and give the one-tailed P of the Wilcoxon signed-rank test of their "
      "differences for \"AFADA takes fewer steps\" (zero differences dropped; exact below 50 without ties, else the "
      "normal approximation).\n\n";
  md += "| field | q |" + swept.header() +
        " AFADA median | self-nav median | U | n1 | n2 | P | P one-tailed | AFADA failed | self-nav failed | AFADA "
        "fewer / more (paired) | P paired one-tailed |\n";
  md += "|---|---|" + swept.rule_text() + "---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Compared& c : table) {
    md += fmt::format("| {} | {} |", c.condition.field, num(c.condition.q)) + swept.cells(c.condition);
    const std::string u = c.test ? fmt::format("{:.1f}", c.test->u) : std::string("–");
    md += fmt::format(" {} | {} | {} | {} | {} | {} | {} | {} of {} | {} of {} | {} / {} of {} | {} |\n",
                      cell_or_dash(median_of(c.afada), "{:g}"), cell_or_dash(median_of(c.self_nav), "{:g}"),
                      u, c.afada.steps.size(), c.self_nav.steps.size(),
                      c.test ? p_text(c.test->p) : "–", c.test ? p_text(c.p_one_tailed) : "–", c.afada.failed(),
                      c.afada.trials, c.self_nav.failed(), c.self_nav.trials, c.paired.afada_fewer, c.paired.afada_more,
                      c.paired.pairs, c.paired.test ? p_text(c.paired.p_one_tailed) : "–");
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

}  // namespace afada
