// The scenario fuzzer: random maps and scenarios (tests/scenario_fuzz.hpp) run in
// process, each twice, on the grid backend and on a small SUMO sample. Every case
// must end without a crash (and, in the asan build, without a sanitizer report),
// keep the oracles at zero (the safety monitor's collisions and illegal moves; on
// SUMO also our footprint oracle and SUMO's own collision count), rebuild from its
// moves.csv alone a timeline in which no two vehicles ever hold one cell, and give
// the same moves.csv and metrics.json bytes twice. A generated scenario the input
// checks refuse is counted (a few are expected: the generator does not redo every
// check) and must be refused as bad input, not with a crash.
//
// A failing case prints its seed and keeps its files (fuzz.map and scenario.yaml)
// under $AFADA_FUZZ_KEEP (default: the temp folder's afada-fuzz-failures/), so that
// `afada run .../scenario.yaml --out X` reproduces it alone; a case that crashes
// prints its seed and the folder it ran in, which the crash leaves in place.
//
// The environment sets the size: AFADA_FUZZ_CASES grid cases from seed
// AFADA_FUZZ_SEED (default 1), AFADA_FUZZ_SUMO_CASES SUMO cases (scripts/soak.sh
// runs thousands).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "scenario_fuzz.hpp"
#include "sim/scenario.hpp"
#include "sim/traffic_report.hpp"
#include "sim/traffic_run.hpp"
#include "sumo/sumo_backend.hpp"
#include "timeline.hpp"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

namespace afada {
namespace {

namespace fs = std::filesystem;
using testing::FuzzCase;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// The asan build runs each case some five times slower: fewer of them by default,
// so that both builds together stay within a few minutes on two cores.
constexpr std::uint64_t kGridCases = kSanitized ? 150 : 400;
constexpr std::uint64_t kSumoCases = kSanitized ? 3 : 6;

std::uint64_t env_number(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  return std::stoull(v);
}

struct Outcome {
  bool refused = false;
  std::string refusal;
  std::string moves_csv;
  std::string metrics;  // metrics.json without its wall clock
  std::size_t collisions = 0, illegal_moves = 0;
  std::size_t our_oracle = 0, sumo_collisions = 0;  // SUMO only
};

// moves.csv's rows read back, vehicles numbered by their first row.
std::vector<MoveRecord> parse_moves(const std::string& csv) {
  std::vector<MoveRecord> out;
  std::map<std::string, std::uint32_t> ids;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  const auto cell = [](const std::string& x, const std::string& y) -> std::optional<Position> {
    if (x.empty()) return std::nullopt;
    return Position{std::stoi(x), std::stoi(y)};
  };
  while (std::getline(in, line)) {
    const auto f = testing::cells_of(line);
    if (f.size() != 7) {
      ADD_FAILURE() << "moves.csv row: " << line;
      continue;
    }
    MoveRecord m;
    m.vehicle = VehicleId{ids.emplace(f[0], static_cast<std::uint32_t>(ids.size())).first->second};
    m.t_depart_s = std::stod(f[1]);
    m.under_way = f[2].empty();
    m.t_arrive_s = m.under_way ? testing::kForever : std::stod(f[2]);  // it holds its cells to the end
    m.from = cell(f[3], f[4]);
    m.to = cell(f[5], f[6]);
    out.push_back(m);
  }
  return out;
}

Outcome run_case(const FuzzCase& c, const fs::path& dir, bool sumo) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "fuzz.map") << c.map_text;
  std::ofstream(dir / "scenario.yaml") << c.yaml;
  Outcome o;
  Scenario s;
  try {
    s = read_scenario(dir / "scenario.yaml");
    finalize_scenario(s);
    if (sumo) sumo::check_sumo_network(s);
  } catch (const InputError& e) {
    o.refused = true;
    o.refusal = e.what();
    return o;
  }
  auto backend = std::make_shared<sumo::SumoBackend>();
  TrafficRun::WorldFactory factory;
  if (sumo) {
    fs::create_directories(dir / "sumo");
    factory = sumo::prepare_sumo(s, dir / "sumo", true, backend);
  }
  TrafficRun run(std::move(s), factory);
  run.run();
  TrafficReportInfo info;
  info.scenario_file = "scenario.yaml";
  nlohmann::ordered_json m = traffic_metrics(run, info);
  m.erase("wall_clock");
  o.metrics = m.dump(1);
  o.moves_csv = moves_csv(run);
  o.collisions = run.safety().collisions();
  o.illegal_moves = run.safety().illegal_moves();
  if (backend->world != nullptr) {
    o.our_oracle = backend->world->overlaps().size();
    o.sumo_collisions = backend->world->sumo_collisions();
  }
  return o;
}

// What a crash prints (a signal, or a sanitizer's report ending the process): the
// case's seed and where its files are, written before the case runs, so that the
// handler only hands the bytes to write().
char g_crash_note[1024] = {};

void write_crash_note() {
  const ssize_t ignored = ::write(STDERR_FILENO, g_crash_note, std::strlen(g_crash_note));
  (void)ignored;
}

#if defined(__SANITIZE_ADDRESS__)
extern "C" void on_sanitizer_death() { write_crash_note(); }
#else
extern "C" void on_crash(int sig) {
  write_crash_note();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}
#endif

void note_case(const std::string& where, const fs::path& dir) {
  static const bool installed = [] {
#if defined(__SANITIZE_ADDRESS__)
    // The sanitizers catch the signals themselves, report, then call this.
    __sanitizer_set_death_callback(on_sanitizer_death);
#else
    for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(sig, on_crash);
#endif
    return true;
  }();
  (void)installed;
  const std::string note = fmt::format("\n{} crashed; its files: {} (afada run {} --out OUT)\n", where, dir.string(),
                                       (dir / "scenario.yaml").string());
  std::snprintf(g_crash_note, sizeof g_crash_note, "%s", note.c_str());
}

fs::path keep_dir() {
  const char* v = std::getenv("AFADA_FUZZ_KEEP");
  return v != nullptr && *v != '\0' ? fs::path(v) : fs::temp_directory_path() / "afada-fuzz-failures";
}

struct Tally {
  std::uint64_t cases = 0, refused = 0;
  std::string first_refusal;
};

// The checks of one case's two runs (in the same folder: metrics.json names the
// map's path).
void compare(const Outcome& a, const Outcome& b, const std::string& where) {
  EXPECT_EQ(a.collisions, 0U) << where << ": collisions";
  EXPECT_EQ(a.illegal_moves, 0U) << where << ": illegal moves";
  EXPECT_EQ(a.our_oracle, 0U) << where << ": our oracle";
  EXPECT_EQ(a.sumo_collisions, 0U) << where << ": sumo collisions";
  EXPECT_EQ(testing::overlaps_from_moves(parse_moves(a.moves_csv)), 0U) << where << ": the timeline of moves.csv";
  EXPECT_TRUE(a.moves_csv == b.moves_csv) << where << ": moves.csv differs between two runs";
  EXPECT_TRUE(a.metrics == b.metrics) << where << ": metrics.json differs between two runs";
}

// One case: run twice, check, and keep its files if anything failed.
void check_case(std::uint64_t seed, bool sumo, const fs::path& work, Tally& tally) {
  const FuzzCase c = testing::make_fuzz_case(seed, sumo);
  const std::string where = fmt::format("fuzz case seed {} ({}, {})", seed, c.kind, sumo ? "sumo" : "grid");
  const int failures_before = ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
  note_case(where, work / "a");
  // Anything but bad input that ends a run (an exception) fails the case.
  const auto run = [&]() -> std::optional<Outcome> {
    try {
      return run_case(c, work / "a", sumo);
    } catch (const std::exception& e) {
      ADD_FAILURE() << where << ": the run threw: " << e.what();
      return std::nullopt;
    }
  };
  const std::optional<Outcome> first = run();
  ++tally.cases;
  if (first && first->refused) {
    ++tally.refused;
    if (tally.first_refusal.empty()) tally.first_refusal = where + ": " + first->refusal;
    return;
  }
  const std::optional<Outcome> second = first ? run() : std::nullopt;
  if (first && second) compare(*first, *second, where);
  if (::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count() != failures_before) {
    const fs::path keep = keep_dir() / fmt::format("seed-{}-{}", seed, sumo ? "sumo" : "grid");
    fs::create_directories(keep);
    std::ofstream(keep / "fuzz.map") << c.map_text;
    std::ofstream(keep / "scenario.yaml") << c.yaml;
    std::cerr << where << " failed; reproduce alone with\n  afada run " << (keep / "scenario.yaml").string()
              << " --out " << (keep / "out").string() << "\nor AFADA_FUZZ_SEED=" << seed
              << (sumo ? " AFADA_FUZZ_CASES=0 AFADA_FUZZ_SUMO_CASES=1" : " AFADA_FUZZ_CASES=1 AFADA_FUZZ_SUMO_CASES=0")
              << " test_fuzz\n";
  }
}

class Fuzz : public testing::CliTest {
 protected:
  void run_cases(bool sumo, std::uint64_t default_count) {
    const std::uint64_t first = env_number("AFADA_FUZZ_SEED", 1);
    const std::uint64_t count = env_number(sumo ? "AFADA_FUZZ_SUMO_CASES" : "AFADA_FUZZ_CASES", default_count);
    Tally tally;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::uint64_t k = 0; k < count; ++k) {
      check_case(first + k, sumo, dir_, tally);
      if (::testing::Test::HasFatalFailure()) return;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << fmt::format("{} {} cases from seed {}: {} refused as bad input, {:.1f} s\n", tally.cases,
                             sumo ? "SUMO" : "grid", first, tally.refused, wall);
    if (!tally.first_refusal.empty()) std::cout << "  first refusal: " << tally.first_refusal << '\n';
    // Most generated scenarios must run, or the fuzzer tests only the input checks.
    EXPECT_LE(tally.refused * 5, tally.cases) << tally.first_refusal;
  }
};

TEST_F(Fuzz, GridCases) { run_cases(false, kGridCases); }

TEST_F(Fuzz, SumoSample) { run_cases(true, kSumoCases); }

}  // namespace
}  // namespace afada
