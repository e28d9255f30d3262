// Parking lots (parking/lot_generator.hpp): for a range of sizes every bay and
// aisle cell is reachable from an entry and reaches an exit, aisles are one-way
// and never meet head-on, the bay count is what was asked; checked by a BFS of
// its own over GridMap::move_allowed. Also the paper's demo file, the shipped lots
// and their SUMO networks, and `afada parking generate` as a user runs it.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <deque>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "parking/lot_generator.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;
using parking::LotDef;
using parking::LotRequest;
using testing::CliResult;
using testing::slurp;

const fs::path kParkingDir = fs::path(AFADA_SOURCE_DIR) / "parking";

// ---- the independent checker -------------------------------------------------

bool edge(const GridMap& m, Position p, Direction d) {
  const Position q = step(p, d);
  return m.has_cell(p) && m.has_cell(q) && GridMap::move_allowed(m.at(p), m.at(q), d);
}

// Cells reachable from `sources` along moves (or against them, `backwards`).
std::set<Position> reach(const GridMap& m, const std::vector<Position>& sources, bool backwards) {
  std::set<Position> seen(sources.begin(), sources.end());
  std::deque<Position> todo(sources.begin(), sources.end());
  while (!todo.empty()) {
    const Position p = todo.front();
    todo.pop_front();
    for (Direction d : kDirections) {
      const Position q = step(p, d);
      const bool move = backwards ? edge(m, q, opposite(d)) : edge(m, p, d);
      if (move && seen.insert(q).second) todo.push_back(q);
    }
  }
  return seen;
}

// Everything wrong with a map as a parking lot; empty when it is well-formed.
std::vector<std::string> lot_problems(const GridMap& m) {
  std::vector<std::string> problems;
  std::vector<Position> entries, exits, cells;
  for (int y = 0; y < m.height(); ++y) {
    for (int x = 0; x < m.width(); ++x) {
      if (!m.has_cell({x, y})) continue;
      cells.push_back({x, y});
      if (m.at({x, y}).entry) entries.push_back({x, y});
      if (m.at({x, y}).exit) exits.push_back({x, y});
    }
  }
  if (entries.empty() || exits.empty()) problems.push_back("no entry or no exit");
  const auto from_entries = reach(m, entries, false);
  const auto to_exits = reach(m, exits, true);
  for (Position p : cells) {
    const CellSpec& s = m.at(p);
    const std::string at = to_string(p);
    if (!from_entries.count(p)) problems.push_back(at + " cannot be reached from an entry");
    if (!to_exits.count(p)) problems.push_back(at + " cannot reach an exit");
    if (s.kind == CellKind::Bay) {
      if (s.entry || s.exit) problems.push_back(at + " is a bay and an entry or exit");
      continue;
    }
    const bool on_edge = p.x == 0 || p.y == 0 || p.x == m.width() - 1 || p.y == m.height() - 1;
    if ((s.entry || s.exit) && !on_edge) problems.push_back(at + " is an entry or exit inside the lot");
    // One-way: never both ways along a line, and something to leave by.
    const DirectionSet e = s.exits;
    if (e.empty()) problems.push_back(at + " has no exit");
    if ((e.contains(Direction::North) && e.contains(Direction::South)) ||
        (e.contains(Direction::East) && e.contains(Direction::West))) {
      problems.push_back(at + " is two-way");
    }
    bool onwards = false;  // an exit into another aisle cell
    for (Direction d : kDirections) {
      if (!e.contains(d)) continue;
      const Position q = step(p, d);
      // An exit cell may point off the grid: that is the way out of the lot.
      if (!m.has_cell(q) && !(s.exit && !m.inside(q))) problems.push_back(at + " points at no cell");
      if (!m.has_cell(q) || m.at(q).kind == CellKind::Bay) continue;
      onwards = true;
      if (m.at(q).exits.contains(opposite(d))) problems.push_back(at + " and " + to_string(q) + " meet head-on");
    }
    if (!onwards && !s.exit) problems.push_back(at + " leads only into bays");
  }
  return problems;
}

int bay_count(const GridMap& m) {
  int n = 0;
  for (int y = 0; y < m.height(); ++y) {
    for (int x = 0; x < m.width(); ++x) n += m.has_cell({x, y}) && m.at({x, y}).kind == CellKind::Bay;
  }
  return n;
}

std::string problems_text(const std::vector<std::string>& problems) {
  std::string s;
  for (std::size_t i = 0; i < problems.size() && i < 10; ++i) s += problems[i] + "\n";
  return s;
}

// The grid rows of afada map text.
std::vector<std::string> grid_rows(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> rows;
  bool in_grid = false;
  for (std::string line; std::getline(in, line);) {
    if (in_grid && (line.empty() || line[0] == '#' || std::islower(static_cast<unsigned char>(line[0])))) break;
    if (in_grid) rows.push_back(line);
    if (line == "map") in_grid = true;
  }
  return rows;
}

// ---- the checker itself catches broken lots ----------------------------------

TEST(ParkingLotChecker, FindsWhatIsWrong) {
  // Aisles meeting head-on, a bay nobody reaches, a cell pointing at a wall.
  const GridMap head_on = GridMap::parse("type afada\nheight 2\nwidth 3\nmap\n><P\n^v@\nentry 0 1\nexit 1 1\n", "t");
  EXPECT_FALSE(lot_problems(head_on).empty());
  const GridMap lonely_bay =
      GridMap::parse("type afada\nheight 2\nwidth 4\nmap\n>vPP\n^v@@\nentry 0 1\nexit 1 1\n", "t");
  const auto p = lot_problems(lonely_bay);
  EXPECT_NE(problems_text(p).find("(3,0) cannot be reached"), std::string::npos) << problems_text(p);
  EXPECT_NE(problems_text(p).find("(3,0) cannot reach an exit"), std::string::npos) << problems_text(p);
  const GridMap wall = GridMap::parse("type afada\nheight 2\nwidth 3\nmap\n>v@\n^>@\nentry 0 1\nexit 1 1\n", "t");
  EXPECT_NE(problems_text(lot_problems(wall)).find("(1,1) points at no cell"), std::string::npos);
  const GridMap two_way = GridMap::parse("type afada\nheight 2\nwidth 2\nmap\n>v\n^.\nentry 0 1\nexit 1 1\n", "t");
  EXPECT_NE(problems_text(lot_problems(two_way)).find("two-way"), std::string::npos);
}

// ---- generated lots ------------------------------------------------------------

TEST(ParkingLot, WellFormedForARangeOfSizes) {
  int lots = 0;
  for (int aisles : {2, 4, 6, 10}) {
    for (int per_side : {1, 2, 3, 7, 10, 11, 23}) {
      for (int block : {1, 2, 5, 10}) {
        for (int entries : {1, aisles / 2}) {
          for (int exits : {1, aisles / 2}) {
            const LotDef def{aisles, per_side, block, entries, exits};
            const GridMap m = parking::generate_lot(def);
            const parking::LotSize size = parking::lot_size(def);
            const std::string what = parking::lot_options(def);
            EXPECT_EQ(problems_text(lot_problems(m)), "") << what;
            EXPECT_EQ(bay_count(m), size.bays) << what;
            EXPECT_EQ(static_cast<int>(m.cell_count()), size.cells) << what;
            EXPECT_EQ(m.width(), size.width) << what;
            EXPECT_EQ(m.height(), size.height) << what;
            EXPECT_GE(size.bays, 2 * aisles * per_side) << what;
            // Entries, exits and their names.
            for (int i = 1; i <= entries; ++i) EXPECT_TRUE(m.at(*m.named(fmt::format("entry{}", i))).entry) << what;
            for (int i = 1; i <= exits; ++i) EXPECT_TRUE(m.at(*m.named(fmt::format("exit{}", i))).exit) << what;
            EXPECT_EQ(m.names().size(), static_cast<std::size_t>(entries + exits)) << what;
            ++lots;
          }
        }
      }
    }
  }
  EXPECT_GT(lots, 300);
}

TEST(ParkingLot, BlocksAreCutByCrossAisles) {
  // 7 bays per side, at most 3 in a row: blocks of 3, 2, 2 and two cross-aisles between.
  const auto rows = grid_rows(parking::lot_map_text({4, 7, 3, 1, 1}));
  ASSERT_EQ(rows.size(), 13U);
  std::vector<std::size_t> cross;
  for (std::size_t y = 0; y < rows.size(); ++y) {
    if (rows[y].find("PP") == std::string::npos && rows[y][1] != 'P') cross.push_back(y);
  }
  EXPECT_EQ(cross, (std::vector<std::size_t>{1, 5, 8, 11}));
  EXPECT_EQ(rows[5], "P^<<<<<<<<<P");  // the first below the top flows west
  EXPECT_EQ(rows[8], "P>>>>>>>>>vP");  // then east
}

TEST(ParkingLot, TheHeaderExampleIsWhatTheGeneratorWrites) {
  // The ASCII example in lot_generator.hpp, read from the header itself.
  const std::string header = slurp(fs::path(AFADA_SOURCE_DIR) / "src/parking/lot_generator.hpp");
  std::vector<std::string> example;
  // Lines "//   <grid row>[ <comment>]" (no std::regex: GCC 12 warns in it under ASan).
  std::istringstream in(header);
  for (std::string line; std::getline(in, line);) {
    const std::string lead = "//   ";
    if (line.rfind(lead, 0) != 0) continue;
    const std::string rest = line.substr(lead.size());
    const std::size_t end = rest.find_first_not_of("@P^v<>");
    const std::string grid = rest.substr(0, end);
    if (!grid.empty() && (end == std::string::npos || std::isspace(static_cast<unsigned char>(rest[end])))) {
      example.push_back(grid);
    }
  }
  EXPECT_EQ(grid_rows(parking::lot_map_text({4, 3, 10, 2, 2})), example);
}

TEST(ParkingLot, SmallLotGolden) {
  EXPECT_EQ(parking::lot_map_text({2, 2, 10, 1, 1}),
            "type afada\nheight 6\nwidth 6\nmap\n"
            "@PPPP@\n"
            "P>>>vP\n"
            "P^PPvP\n"
            "P^PPvP\n"
            "P^<<<P\n"
            "@^PPv@\n"
            "# parking lot: 2 one-way aisles, 2 bays per side in 1 block of at most 10, 1 entry, 1 exit\n"
            "# 6x6 grid, 32 cells, 18 bays (docs: parking/README.md)\n"
            "# generated by: afada parking generate --aisles 2 --bays-per-side 2 --block 10 --entries 1 --exits 1\n"
            "exits 4 4 SW\n"
            "entry 1 5\n"
            "exit 4 5\n"
            "name entry1 1 5\n"
            "name exit1 4 5\n");
}

TEST(ParkingLot, ChoosesTheLeastLotWithTheBaysAsked) {
  for (int bays : {1, 5, 18, 19, 50, 199, 200, 1000, 3333}) {
    for (int entries : {1, 3}) {
      LotRequest r;
      r.bays = bays;
      r.entries = r.exits = entries;
      const LotDef d = parking::choose_layout(r);
      const int got = parking::lot_size(d).bays;
      EXPECT_GE(got, bays);
      EXPECT_EQ(d.entries, entries);
      EXPECT_GE(d.aisles, 2 * entries);
      // Nothing with a shorter longer side reaches the count (the most square lot).
      const auto longer = [](const LotDef& x) {
        return std::max(parking::lot_size(x).width, parking::lot_size(x).height);
      };
      for (int k = 2 * entries; 3 * k < longer(d); k += 2) {
        for (int m = 1; parking::lot_size({k, m, d.block, entries, entries}).height < longer(d); ++m) {
          EXPECT_LT(parking::lot_size({k, m, d.block, entries, entries}).bays, bays) << k << " " << m;
        }
      }
      // One dimension given: the least value of the other.
      r.aisles = d.aisles;
      const LotDef per_side = parking::choose_layout(r);
      EXPECT_GE(parking::lot_size(per_side).bays, bays);
      if (per_side.bays_per_side > 1) {
        EXPECT_LT(parking::lot_size({d.aisles, per_side.bays_per_side - 1, d.block, entries, entries}).bays, bays);
      }
      r.aisles.reset();
      r.bays_per_side = 5;
      const LotDef aisles = parking::choose_layout(r);
      EXPECT_EQ(aisles.bays_per_side, 5);
      EXPECT_GE(parking::lot_size(aisles).bays, bays);
      if (aisles.aisles > 2 * entries) {
        EXPECT_LT(parking::lot_size({aisles.aisles - 2, 5, d.block, entries, entries}).bays, bays);
      }
    }
  }
}

void expect_refused(const LotRequest& r, const std::string& words) {
  try {
    parking::choose_layout(r);
    ADD_FAILURE() << "accepted, expected: " << words;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(ParkingLot, BadRequestsAreRefusedByName) {
  LotRequest none;
  expect_refused(none, "--bays N, or --aisles K and --bays-per-side M");
  LotRequest r;
  r.bays = 0;
  expect_refused(r, "--bays 0");
  r.bays = 10;
  r.aisles = 3;
  expect_refused(r, "--aisles 3: expected an even number");
  r.aisles = 4;
  r.entries = 3;
  expect_refused(r, "--entries 3: expected 1 to 2");
  r.entries = 1;
  r.exits = 0;
  expect_refused(r, "--exits 0");
  r.exits = 1;
  r.block = 0;
  expect_refused(r, "--block 0");
  r.block = 10;
  r.bays_per_side = 1;
  r.bays = 1000;
  expect_refused(r, "give only");
  r.aisles.reset();
  r.bays_per_side.reset();
  r.bays = 100'000'000;
  expect_refused(r, "no lot of at most 4096");
  EXPECT_THROW(parking::lot_map_text({2000, 2, 10, 1, 1}), InputError);
}

// ---- shipped files --------------------------------------------------------------

std::string doc_example() {
  const std::string doc = slurp(fs::path(AFADA_SOURCE_DIR) / "docs/map-format.md");
  const std::size_t heading = doc.find("### Example: the paper's 4");
  const std::size_t open = doc.find("```\n", heading);
  const std::size_t close = doc.find("```", open + 4);
  if (heading == std::string::npos || open == std::string::npos || close == std::string::npos) return "";
  return doc.substr(open + 4, close - open - 4);
}

TEST(ParkingLot, DemoIsTheDocsExampleAndWellFormed) {
  const std::string example = doc_example();
  ASSERT_FALSE(example.empty());
  EXPECT_EQ(slurp(kParkingDir / "demo-4x4.map"), example);
  const GridMap demo = GridMap::read(kParkingDir / "demo-4x4.map");
  EXPECT_EQ(problems_text(lot_problems(demo)), "");
  EXPECT_EQ(bay_count(demo), 8);
}

// Every map in parking/, or only those `afada parking generate` wrote (the others
// written by hand).
std::vector<fs::path> shipped_maps(bool generated_only) {
  std::vector<fs::path> maps;
  for (const auto& e : fs::directory_iterator(kParkingDir)) {
    if (e.path().extension() != ".map") continue;
    if (!generated_only || slurp(e.path()).find("# generated by: ") != std::string::npos) maps.push_back(e.path());
  }
  std::sort(maps.begin(), maps.end());
  return maps;
}

class ParkingCli : public testing::CliTest {};

TEST_F(ParkingCli, ShippedLotsAreWellFormedAndRebuildExactly) {
  // The other layouts' own checks are in test_parking_layouts.cpp.
  const auto lots = shipped_maps(true);
  ASSERT_GE(lots.size(), 8U);
  int largest = 0;
  for (const fs::path& lot : lots) {
    const std::string text = slurp(lot);
    const GridMap m = GridMap::read(lot);
    if (text.find(" --layout ") == std::string::npos) {
      EXPECT_EQ(problems_text(lot_problems(m)), "") << lot;
    }
    largest = std::max(largest, bay_count(m));
    const std::string marker = "# generated by: afada parking generate ";
    const std::size_t at = text.find(marker);
    ASSERT_NE(at, std::string::npos) << lot;
    const std::size_t from = at + marker.size();
    const std::string options = text.substr(from, text.find('\n', from) - from);
    ASSERT_FALSE(options.empty()) << lot;
    const fs::path again = dir_ / lot.filename();
    const CliResult r = afada("parking generate " + options + " -q --out " + again.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(slurp(again), text) << lot << " is stale: rerun parking/make_lots.sh";
  }
  EXPECT_GE(largest, 1000);  // for the scale scenario
}

TEST_F(ParkingCli, ShippedNetworksAreUpToDate) {
  const auto maps = shipped_maps(false);
  ASSERT_GE(maps.size(), 9U);
  for (const fs::path& map : maps) {
    const std::string stem = map.stem().string();
    const fs::path shipped = kParkingDir / "sumo" / (stem + ".net.xml");
    ASSERT_TRUE(fs::exists(shipped)) << shipped;
    const CliResult r = afada("net " + map.string() + " -q --out " + dir_.string());
    ASSERT_EQ(r.exit_code, 0) << r.output();
    EXPECT_EQ(slurp(dir_ / (stem + ".net.xml")), slurp(shipped)) << shipped << " is stale: rerun parking/make_lots.sh";
  }
}

// ---- the command line -------------------------------------------------------------

TEST_F(ParkingCli, HelpListsTheOptions) {
  const CliResult r = afada("parking generate --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* opt : {"--bays", "--aisles", "--bays-per-side", "--block", "--entries", "--exits", "--out", "--sumo",
                          "--cell-size", "--quiet"}) {
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt << "\n" << r.out;
  }
  const CliResult parking = afada("parking --help");
  EXPECT_EQ(parking.exit_code, 0);
  EXPECT_NE(parking.out.find("generate"), std::string::npos) << parking.out;
  EXPECT_EQ(afada("parking").exit_code, 2);  // a subcommand is required
}

TEST_F(ParkingCli, WritesALotThatLoads) {
  const fs::path out = dir_ / "lot.map";
  const CliResult r = afada("parking generate --bays 120 --entries 2 --exits 2 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const GridMap m = GridMap::read(out);
  EXPECT_GE(bay_count(m), 120);
  EXPECT_EQ(problems_text(lot_problems(m)), "");
  EXPECT_NE(r.out.find(fmt::format("{} bays", bay_count(m))), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(out.string()), std::string::npos) << r.out;
  EXPECT_EQ(afada("parking generate --bays 120 --entries 2 --exits 2 -q --out " + out.string()).out, "");
}

TEST_F(ParkingCli, WritesTheSumoNetworkToo) {
  const fs::path out = dir_ / "small.map";
  const fs::path net = dir_ / "net";
  const CliResult r =
      afada("parking generate --aisles 4 --bays-per-side 3 --sumo " + net.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output();
  EXPECT_TRUE(fs::exists(out));
  for (const char* ext : {".nod.xml", ".edg.xml", ".net.xml"})
    EXPECT_TRUE(fs::exists(net / (std::string("small") + ext)));
  EXPECT_NE(slurp(net / "small.net.xml").find("\"c7_6-c7_5\""), std::string::npos);  // from the entry (7,6)
}

TEST_F(ParkingCli, BadInputExitsTwoAndWritesNothing) {
  const fs::path out = dir_ / "lot.map";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--bays 0", "--bays 0: expected at least 1"},
      {"--bays -5", "--bays -5"},
      {"--bays lots", "--bays"},
      {"--aisles 3 --bays-per-side 4", "--aisles 3: expected an even number"},
      {"--aisles 4 --bays-per-side 4 --entries 3", "--entries 3: expected 1 to 2"},
      {"--aisles 4", "--bays N, or --aisles K and --bays-per-side M"},
      {"--bays 10 --block 0", "--block 0"},
      {"--bays 10 --frobnicate", "--frobnicate"},
      {"--bays 100000000", "no lot of at most 4096"},
  };
  for (const auto& [args, message] : cases) {
    const CliResult r = afada("parking generate " + args + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  const CliResult no_out = afada("parking generate --bays 10");
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_NE(no_out.err.find("--out"), std::string::npos) << no_out.err;
  const CliResult no_folder = afada("parking generate --bays 10 --out " + (dir_ / "none" / "lot.map").string());
  EXPECT_EQ(no_folder.exit_code, 2);
  EXPECT_NE(no_folder.err.find("does not exist"), std::string::npos) << no_folder.err;
}

}  // namespace
}  // namespace afada
