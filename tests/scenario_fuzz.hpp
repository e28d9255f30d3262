// Random scenarios for the fuzzer (tests/test_fuzz.cpp): a map and a YAML scenario
// drawn from one seed, written as files and read by the real parsers, so that a
// failing case is the pair of files `afada run` takes. Every key of
// docs/scenario-format.md that a run on one map can use is drawn: maps of random
// sizes with obstacles, one-way and may-fail cells, or generated parking lots with
// a demand; vehicles (late entries, leaving, dwelling, orders); both controllers
// and reservation protocols, every tie break; routing timing and recovery; loss,
// duplication, latency and jitter on both links; move times and jitter; the
// paper's failure process; scripted add, remove, crash and recover events at
// random times, kept valid by following the floor as the events change it.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "parking/lot_generator.hpp"

namespace afada::testing {

struct FuzzCase {
  std::uint64_t seed = 0;
  std::string map_text;  // the map file, fuzz.map beside the scenario
  std::string yaml;      // the scenario, naming `map: fuzz.map`
  std::string kind;      // "floor" or "lot", for messages
};

namespace fuzz_detail {

inline double round3(double v) { return static_cast<double>(static_cast<long long>(v * 1000.0 + 0.5)) / 1000.0; }

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed, StreamPurpose::Test, 0xF022) {}
  bool chance(double p) { return rng_.bernoulli(p); }
  int between(int lo, int hi) { return lo + static_cast<int>(rng_.below(static_cast<std::uint64_t>(hi - lo + 1))); }
  double real(double lo, double hi) { return round3(rng_.uniform(lo, hi)); }
  template <typename T>
  const T& pick(const std::vector<T>& v) {
    return v[rng_.below(v.size())];
  }

 private:
  Rng rng_;
};

struct Slot {
  int x = 0, y = 0;
  bool operator<(const Slot& o) const { return y != o.y ? y < o.y : x < o.x; }
  bool operator==(const Slot& o) const { return x == o.x && y == o.y; }
};

inline std::string cell(const Slot& s) { return fmt::format("[{}, {}]", s.x, s.y); }

// One drawing of a floor of w x h slots.
inline void fill_floor(Draw& d, int w, int h, double p_block, double p_one_way, std::vector<Slot>& cells,
                       std::vector<Slot>& blocked, std::string& grid, std::string& directives) {
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (d.chance(p_block)) {
        grid += '@';
        blocked.push_back({x, y});
        continue;
      }
      cells.push_back({x, y});
      grid += d.chance(p_one_way) ? "^>v<"[d.between(0, 3)] : '.';
      if (d.chance(0.2)) directives += fmt::format("may-fail {} {}\n", x, y);
    }
    grid += '\n';
  }
}

// A random floor: obstacles, a few one-way cells, may-fail cells; at least two
// cells. `sumo`: no one-way cells and fewer obstacles, so that netconvert gets a
// network (check_network_cells) more often than not.
inline std::string floor_map(Draw& d, bool sumo, std::vector<Slot>& cells, std::vector<Slot>& blocked) {
  const bool big = !sumo && d.chance(0.2);
  const int w = sumo ? d.between(3, 7) : d.between(2, big ? 20 : 10);
  const int h = sumo ? d.between(2, 6) : d.between(2, big ? 16 : 8);
  const double p_block = d.real(0.0, sumo ? 0.15 : 0.3);
  const double p_one_way = sumo ? 0.0 : d.pick(std::vector<double>{0.0, 0.0, 0.05, 0.15});
  std::string grid;
  std::string directives;
  // Drawn again until it has two cells: a vehicle needs somewhere to go.
  for (int attempt = 0; cells.size() < 2; ++attempt) {
    cells.clear();
    blocked.clear();
    grid.clear();
    directives.clear();
    fill_floor(d, w, h, attempt < 3 ? p_block : 0.0, p_one_way, cells, blocked, grid, directives);
  }
  return fmt::format("type afada\nheight {}\nwidth {}\nmap\n{}{}", h, w, grid, directives);
}

// A small generated lot (src/parking/lot_generator.hpp): every layout and access.
inline std::string lot_map(Draw& d) {
  using parking::LotAccess;
  using parking::LotDef;
  using parking::LotLayout;
  LotDef def;
  def.layout = d.pick(std::vector<LotLayout>{LotLayout::OneWay, LotLayout::TwoWay, LotLayout::Mixed, LotLayout::Comb});
  def.aisles = def.layout == LotLayout::OneWay ? 2 : d.between(1, 3);
  if (def.layout == LotLayout::Comb) def.aisles = 1;
  def.bays_per_side = d.between(1, 4);
  def.block = d.between(2, 4);
  if (def.layout != LotLayout::OneWay && d.chance(0.3)) def.access = LotAccess::Single;
  if (def.layout == LotLayout::Comb) {
    def.block = LotDef{}.block;
    def.road_bays = d.chance(0.5);
  }
  try {
    parking::check_lot_def(def);
  } catch (const std::exception&) {
    def = LotDef{};
    def.bays_per_side = 2;
  }
  return parking::lot_map_text(def);
}

}  // namespace fuzz_detail

// The case of `seed`. `sumo`: for the SUMO backend (smaller floors, no grid-only
// keys, shorter runs).
inline FuzzCase make_fuzz_case(std::uint64_t seed, bool sumo) {
  using namespace fuzz_detail;
  Draw d(seed);
  FuzzCase c;
  c.seed = seed;
  std::vector<Slot> cells, blocked;
  const bool lot = d.chance(sumo ? 0.3 : 0.25);
  c.kind = lot ? "lot" : "floor";
  c.map_text = lot ? lot_map(d) : floor_map(d, sumo, cells, blocked);
  std::string y = fmt::format("name: fuzz-{}\nmap: fuzz.map\nseed: {}\n", seed, d.between(0, 1000000));
  y += fmt::format("backend: {}\n", sumo ? "sumo" : "grid");
  if (sumo && d.chance(0.5)) {
    y += fmt::format("cell_size_m: {}\nsumo_step_s: {}\n", d.between(5, 12),
                     d.pick(std::vector<double>{0.05, 0.1, 0.2}));
  }
  const bool self_nav = !lot && d.chance(0.15);
  if (self_nav) y += "controller: self_nav\n";
  const double duration = sumo ? d.real(20, 60) : d.real(20, 300);
  y += fmt::format("duration_s: {}\n", duration);
  if (d.chance(0.2)) y += fmt::format("warmup_s: {}\n", d.between(0, 40));

  // The protocol.
  const bool multi = d.chance(0.5);
  const std::string tie = d.pick(std::vector<std::string>{"priority", "random", "inherit"});
  y += fmt::format("protocol: {{reservation: {}, tie_break: {}, random_choice: {}", multi ? "multi" : "single", tie,
                   d.real(0, 1));
  if (multi) y += fmt::format(", horizon: {}", d.between(2, 6));
  if (d.chance(0.3)) y += fmt::format(", push: {}", d.chance(0.5) ? "true" : "false");
  if (tie == "inherit" && d.chance(0.5)) y += fmt::format(", inherit_s: {}", d.real(0.5, 4));
  if (d.chance(0.2)) y += fmt::format(", retry_wait_s: {}", d.real(0.2, 2));
  if (lot && d.chance(0.4)) y += fmt::format(", book_bays: {}", d.chance(0.5) ? "true" : "false");
  y += "}\n";
  if (d.chance(0.3)) {
    const double heartbeat = d.real(1, 3);
    y += fmt::format("routing: {{period_s: {}, heartbeat_s: {}, timeout_s: {}, recovery: {}}}\n", d.real(1, 3),
                     heartbeat, round3(heartbeat * d.real(2, 4)),
                     d.pick(std::vector<std::string>{"keep", "empty", "corrupt"}));
  }
  // Links: the delays stay well inside the protocol's timeouts (reply_timeout_s
  // 0.5 > 2 x horizon x (latency + jitter)).
  const auto link = [&d](const char* key, double loss, double dup) {
    return fmt::format("{}: {{latency_s: {}, jitter_s: {}, loss: {}, duplication: {}}}\n", key, d.real(0.001, 0.015),
                       d.chance(0.5) ? d.real(0, 0.02) : 0.0, d.chance(0.6) ? d.real(0, loss) : 0.0,
                       d.chance(0.4) ? d.real(0, dup) : 0.0);
  };
  y += link("channel", 0.3, 0.2);
  if (d.chance(0.6)) y += link("vehicle_link", 0.2, 0.1);
  if (!sumo && d.chance(0.7)) {
    y += fmt::format("world: {{move_time_s: {}, jitter_s: {}", d.real(0.3, 2), d.chance(0.5) ? d.real(0, 0.8) : 0.0);
    if (!cells.empty() && d.chance(0.3)) {
      y += fmt::format(", cells: [{{cell: {}, move_time_s: {}}}]", cell(d.pick(cells)), d.real(0.5, 4));
    }
    y += "}\n";
  }
  if (d.chance(0.3)) {
    y += fmt::format("dynamics: {{p: {}, q: {}, cells: {}}}\n", d.real(0, 0.05), d.real(0.05, 0.5),
                     cells.empty() || d.chance(0.5) ? d.pick(std::vector<std::string>{"map", "all"})
                                                    : "[" + cell(d.pick(cells)) + "]");
  }

  if (lot) {
    y += fmt::format(
        "parking: {{search: {}, rate_per_h: {}, duration_s: {}, dwell: '{}', entry_choice: {}, "
        "exit_choice: {}}}\n",
        d.chance(0.5) ? "gradient" : "greedy", d.between(30, 600), d.between(30, 200),
        d.pick(std::vector<std::string>{"fixed:20", "exp:40", "uniform:5:60", "lognormal:30:0.5"}),
        d.chance(0.5) ? "uniform" : "round-robin", d.pick(std::vector<std::string>{"uniform", "nearest", "any"}));
    c.yaml = y;
    return c;
  }

  // Scripted events on the floor, valid when they happen: follow which slots hold
  // a cell and which of those an event crashed.
  std::set<Slot> present(cells.begin(), cells.end()), crashed, ever;
  std::vector<double> times;
  const int n_events = d.chance(0.6) ? d.between(1, 8) : 0;
  for (int i = 0; i < n_events; ++i) times.push_back(d.real(0, duration));
  std::sort(times.begin(), times.end());
  std::string events;
  for (const double t : times) {
    std::vector<std::pair<std::string, Slot>> options;
    for (const Slot& s : blocked) {
      if (!present.count(s)) options.push_back({"add", s});
    }
    for (const Slot& s : present) {
      options.push_back({"remove", s});
      options.push_back({crashed.count(s) ? "recover" : "crash", s});
    }
    if (options.empty()) break;
    const auto [what, s] = d.pick(options);
    if (what == "add") {
      present.insert(s);
      ever.insert(s);
    } else if (what == "remove") {
      present.erase(s);
      crashed.erase(s);
    } else if (what == "crash") {
      crashed.insert(s);
    } else {
      crashed.erase(s);
    }
    events += fmt::format("  - {{t_s: {}, {}: {}}}\n", t, what, cell(s));
  }
  if (!events.empty()) y += "events:\n" + events;

  // Vehicles: distinct starts for those placed at 0 s, destinations among the
  // cells and the slots an event adds, distinct last cells for those that stay.
  std::vector<Slot> targets(cells);
  targets.insert(targets.end(), ever.begin(), ever.end());
  std::vector<Slot> starts(cells);
  for (std::size_t i = starts.size(); i > 1; --i) {
    std::swap(starts[i - 1], starts[static_cast<std::size_t>(d.between(0, static_cast<int>(i) - 1))]);
  }
  // The self-nav baseline knows nothing of other vehicles (the paper's single robot):
  // one vehicle alone.
  const int n = self_nav ? 1 : std::max(1, std::min(d.between(1, sumo ? 6 : 16), static_cast<int>(cells.size()) / 2));
  std::set<Slot> last_cells;
  y += "vehicles:\n";
  for (int i = 0; i < n; ++i) {
    const Slot start = starts[static_cast<std::size_t>(i)];
    std::vector<Slot> dest;
    const int k = d.between(1, 3);
    for (int j = 0; j < k; ++j) dest.push_back(d.pick(targets));
    const bool leave = !self_nav && d.chance(0.2);
    const std::string order = k > 1 && d.chance(0.3) ? (d.chance(0.5) ? "any" : "one") : "";
    if (!leave) {
      // Where one that stays may end is its own: its last destination, or any of
      // them when their order is not fixed.
      bool room = true;
      for (std::size_t j = order.empty() ? dest.size() - 1 : 0; j < dest.size(); ++j) {
        std::vector<Slot> free;
        for (const Slot& s : targets) {
          if (!last_cells.count(s)) free.push_back(s);
        }
        if (free.empty()) {
          room = false;
          break;
        }
        dest[j] = d.pick(free);
        last_cells.insert(dest[j]);
      }
      if (!room) break;
    }
    std::string list;
    for (const Slot& s : dest) list += (list.empty() ? "" : ", ") + cell(s);
    y += fmt::format("  - {{start: {}, destinations: [{}]", cell(start), list);
    if (!order.empty()) y += fmt::format(", order: {}", order);
    if (!self_nav && d.chance(0.2)) y += fmt::format(", enter_s: {}", d.real(0.5, duration / 2));
    if (leave) y += ", leave: true";
    if (k > 1 && d.chance(0.3)) y += fmt::format(", dwell_s: {}", d.real(0, 10));
    y += "}\n";
  }
  c.yaml = y;
  return c;
}

}  // namespace afada::testing
