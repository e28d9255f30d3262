// The lot layouts besides one-way (parking/lot_generator.hpp, parking/README.md):
// two-way, mixed and comb, and single access. For a range of sizes each map loads
// through the map reader, has the bays of the documented formula, and in its move
// graph (core/topology.hpp, Boost.Graph) every bay is reached from every entry and
// reaches every exit; two-way cells are two-way. Also the README's pictures, the
// shipped lots and their scenarios, and the options a user may get wrong. The
// one-way lot, unchanged, is tested in test_parking_lot.cpp.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/graph/breadth_first_search.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "core/input_error.hpp"
#include "core/topology.hpp"
#include "parking/lot_generator.hpp"
#include "sim/scenario.hpp"

namespace afada {
namespace {

namespace fs = std::filesystem;
using parking::LotAccess;
using parking::LotDef;
using parking::LotLayout;
using parking::LotRequest;
using testing::CliResult;
using testing::slurp;

const fs::path kSource = fs::path(AFADA_SOURCE_DIR);

// ---- checks on a map ---------------------------------------------------------

struct Ports {
  std::vector<Position> entries, exits, bays, cells;
};

Ports ports_of(const GridMap& m) {
  Ports p;
  for (int y = 0; y < m.height(); ++y) {
    for (int x = 0; x < m.width(); ++x) {
      if (!m.has_cell({x, y})) continue;
      const CellSpec& s = m.at({x, y});
      p.cells.push_back({x, y});
      if (s.entry) p.entries.push_back({x, y});
      if (s.exit) p.exits.push_back({x, y});
      if (s.kind == CellKind::Bay) p.bays.push_back({x, y});
    }
  }
  return p;
}

// Hops from every cell to `target` along the move graph (-1: it cannot get there):
// a BFS over the move graph with its edges reversed.
std::vector<int> hops_to(const Topology& t, const GridMap& m, Position target) {
  const MoveGraph& g = t.graph();
  MoveGraph reversed(t.vertex_count());
  for (auto [e, end] = boost::edges(g); e != end; ++e)
    boost::add_edge(boost::target(*e, g), boost::source(*e, g), reversed);
  std::vector<int> hop(t.vertex_count(), -1);
  const auto s = static_cast<std::size_t>(t.vertex_of(m.id_of(target)));
  hop[s] = 0;
  boost::breadth_first_search(
      reversed, s,
      boost::visitor(boost::make_bfs_visitor(boost::record_distances(
          boost::make_iterator_property_map(hop.begin(), boost::get(boost::vertex_index, reversed)),
          boost::on_tree_edge()))));
  std::vector<int> by_slot(m.slot_count(), -1);
  for (std::size_t v = 0; v < t.vertex_count(); ++v) by_slot[t.cell_of(v).value] = hop[v];
  return by_slot;
}

// Every bay reached from every entry and reaching every exit; every other cell
// reached from some entry and reaching some exit.
std::vector<std::string> reach_problems(const GridMap& m) {
  std::vector<std::string> problems;
  const Ports p = ports_of(m);
  if (p.entries.empty() || p.exits.empty()) problems.push_back("no entry or no exit");
  const Topology t(m);
  std::vector<bool> reached(m.slot_count(), false), reaching(m.slot_count(), false);
  const auto check = [&](const std::vector<int>& hops, Position port, const char* how, std::vector<bool>& any) {
    for (Position c : p.cells) {
      const bool ok = hops[m.id_of(c).value] >= 0;
      if (ok) any[m.id_of(c).value] = true;
      if (!ok && m.at(c).kind == CellKind::Bay)
        problems.push_back(fmt::format("bay {} {} {}", to_string(c), how, to_string(port)));
    }
  };
  for (Position e : p.entries) check(t.distances_from(m.id_of(e)), e, "cannot be reached from entry", reached);
  for (Position x : p.exits) check(hops_to(t, m, x), x, "cannot reach exit", reaching);
  for (Position c : p.cells) {
    if (!reached[m.id_of(c).value]) problems.push_back(to_string(c) + " cannot be reached from an entry");
    if (!reaching[m.id_of(c).value]) problems.push_back(to_string(c) + " cannot reach an exit");
  }
  return problems;
}

bool is_bay(const GridMap& m, Position p) { return m.has_cell(p) && m.at(p).kind == CellKind::Bay; }

// An aisle cell of a lot with cross-aisles: a bay on its left and on its right
// (or a cell of the bottom edge: an entry or exit).
bool in_aisle(const GridMap& m, Position p) {
  return p.y == m.height() - 1 || (is_bay(m, step(p, Direction::West)) && is_bay(m, step(p, Direction::East)));
}

// A cell whose every move to a neighbouring non-bay cell goes both ways, and that
// may leave in all four directions.
bool two_way(const GridMap& m, Position p) {
  if (m.at(p).exits != DirectionSet::all()) return false;
  for (Direction d : kDirections) {
    const Position q = step(p, d);
    if (!m.has_cell(q) || is_bay(m, q)) continue;
    if (!m.can_move(p, d) || !m.can_move(q, opposite(d))) return false;
  }
  return true;
}

// What the layout promises of its aisle cells: two-way all (two-way, comb), or
// two-way aisles and one-way cross-aisles that never meet head-on (mixed). A
// single-access lot's port is two-way in every layout.
std::vector<std::string> direction_problems(const GridMap& m, LotLayout layout) {
  std::vector<std::string> problems;
  for (Position p : ports_of(m).cells) {
    const CellSpec& s = m.at(p);
    if (s.kind == CellKind::Bay) continue;
    const bool port = s.entry && s.exit;
    const bool mixed_cross = layout == LotLayout::Mixed && !in_aisle(m, p);
    if (!mixed_cross && (layout != LotLayout::Mixed || port || p.y < m.height() - 1) && !two_way(m, p)) {
      problems.push_back(to_string(p) + " is not two-way");
    }
    if (!mixed_cross) continue;
    if (s.exits.contains(Direction::East) && s.exits.contains(Direction::West)) {
      problems.push_back(to_string(p) + " is a two-way cross-aisle cell");
    }
    for (Direction d : {Direction::East, Direction::West}) {
      const Position q = step(p, d);
      if (s.exits.contains(d) && m.has_cell(q) && !is_bay(m, q) && m.at(q).exits.contains(opposite(d))) {
        problems.push_back(to_string(p) + " meets " + to_string(q) + " head-on");
      }
    }
  }
  return problems;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (std::size_t i = 0; i < lines.size() && i < 10; ++i) s += lines[i] + "\n";
  return s;
}

// The bay formulas of parking/README.md, written out again.
int documented_bays(const LotDef& d) {
  const int k = d.aisles, m = d.bays_per_side, w = 3 * d.aisles;
  const bool single = d.access == LotAccess::Single;
  if (d.layout == LotLayout::Comb) return 2 * k * m + (d.road_bays ? w - (single ? 1 : 2) : 0);
  const int blocks = (m + d.block - 1) / d.block;
  return 2 * k * m + 2 * (blocks + 1) + 2 * (w - 2) - (single ? 1 : d.entries + d.exits);
}

// ---- generated lots ------------------------------------------------------------

std::vector<LotDef> sample_lots() {
  std::vector<LotDef> lots;
  for (LotLayout layout : {LotLayout::TwoWay, LotLayout::Mixed, LotLayout::Comb}) {
    for (LotAccess access : {LotAccess::Separate, LotAccess::Single}) {
      for (int aisles : {1, 2, 3, 4, 7}) {
        for (int per_side : {1, 2, 5, 11}) {
          const bool comb = layout == LotLayout::Comb;
          const bool single = access == LotAccess::Single;
          if (aisles < (comb || (single && layout == LotLayout::TwoWay) ? 1 : 2)) continue;
          for (int block : comb ? std::vector<int>{10} : std::vector<int>{1, 3, 10}) {
            const int most_entries = comb || single ? 1 : (aisles + 1) / 2;
            const int most_exits = comb || single ? 1 : aisles / 2;
            for (int entries : {1, most_entries}) {
              for (int exits : {1, most_exits}) {
                for (bool road_bays : comb ? std::vector<bool>{false, true} : std::vector<bool>{false}) {
                  lots.push_back({aisles, per_side, block, entries, exits, layout, access, road_bays});
                }
              }
            }
          }
        }
      }
    }
  }
  return lots;
}

TEST(ParkingLayouts, EveryLayoutLoadsReachesEveryBayAndHasTheDocumentedBays) {
  const auto lots = sample_lots();
  for (const LotDef& def : lots) {
    const std::string what = parking::lot_options(def);
    const std::string text = parking::lot_map_text(def);
    const GridMap m = GridMap::parse(text, what);  // the map reader
    const parking::LotSize size = parking::lot_size(def);
    const Ports p = ports_of(m);
    EXPECT_EQ(static_cast<int>(p.bays.size()), documented_bays(def)) << what;
    EXPECT_EQ(size.bays, documented_bays(def)) << what;
    EXPECT_EQ(static_cast<int>(m.cell_count()), size.cells) << what;
    EXPECT_EQ(m.width(), size.width) << what;
    EXPECT_EQ(m.height(), size.height) << what;
    EXPECT_EQ(joined(reach_problems(m)), "") << what;
    EXPECT_EQ(joined(direction_problems(m, def.layout)), "") << what;
    const bool single = def.access == LotAccess::Single;
    EXPECT_EQ(p.entries.size(), static_cast<std::size_t>(single ? 1 : def.entries)) << what;
    EXPECT_EQ(p.exits.size(), static_cast<std::size_t>(single ? 1 : def.exits)) << what;
    for (Position c : p.entries) EXPECT_EQ(m.at(c).exit, single) << what << " " << to_string(c);
    for (std::size_t i = 0; i < p.entries.size(); ++i) EXPECT_EQ(*m.named(fmt::format("entry{}", i + 1)), p.entries[i]);
    for (std::size_t i = 0; i < p.exits.size(); ++i) EXPECT_EQ(*m.named(fmt::format("exit{}", i + 1)), p.exits[i]);
    EXPECT_EQ(parking::lot_map_text(def), text) << what;  // the same bytes again
  }
  EXPECT_GT(lots.size(), 250U);
}

TEST(ParkingLayouts, SingleAccessHasExactlyOneCellThatIsEntryAndExit) {
  for (LotLayout layout : {LotLayout::TwoWay, LotLayout::Mixed, LotLayout::Comb}) {
    for (int aisles : {2, 3, 6}) {
      const LotDef def{aisles, 4, 10, 1, 1, layout, LotAccess::Single, layout == LotLayout::Comb};
      const GridMap m = parking::generate_lot(def);
      const Ports p = ports_of(m);
      ASSERT_EQ(p.entries.size(), 1U) << parking::lot_options(def);
      EXPECT_EQ(p.exits, p.entries) << parking::lot_options(def);
      const Position port = p.entries.front();
      EXPECT_TRUE(two_way(m, port)) << parking::lot_options(def);
      // On the edge, so that its outer side is the way in and out.
      EXPECT_TRUE(port.x == 0 || port.y == m.height() - 1) << to_string(port);
    }
  }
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

TEST(ParkingLayouts, TwoWayIsTheOneWaySkeletonWithTwoWayCells) {
  // Same options, same cells, same bays, same entries and exits; only the arrows go.
  const LotDef one_way{6, 14, 10, 2, 2};
  LotDef two = one_way;
  two.layout = LotLayout::TwoWay;
  const auto a = grid_rows(parking::lot_map_text(one_way));
  const auto b = grid_rows(parking::lot_map_text(two));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t y = 0; y < a.size(); ++y) {
    std::string arrows_gone = a[y];
    std::replace_if(
        arrows_gone.begin(), arrows_gone.end(), [](char c) { return std::string("^>v<").find(c) != std::string::npos; },
        '.');
    EXPECT_EQ(b[y], arrows_gone) << y;
  }
  EXPECT_EQ(ports_of(parking::generate_lot(one_way)).exits, ports_of(parking::generate_lot(two)).exits);
}

bool valid(const LotDef& d) {
  try {
    parking::check_lot_def(d);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

TEST(ParkingLayouts, ChoosesTheLeastLotOfEachLayout) {
  for (LotLayout layout : {LotLayout::TwoWay, LotLayout::Mixed, LotLayout::Comb}) {
    for (LotAccess access : {LotAccess::Separate, LotAccess::Single}) {
      for (int bays : {1, 7, 30, 48, 200, 216, 1000}) {
        LotRequest r;
        r.bays = bays;
        r.layout = layout;
        r.access = access;
        const LotDef d = parking::choose_layout(r);
        const std::string what = fmt::format("{} {} {}", parking::to_string(layout), parking::to_string(access), bays);
        EXPECT_GE(parking::lot_size(d).bays, bays) << what;
        EXPECT_EQ(d.layout, layout);
        EXPECT_EQ(d.access, access);
        // Nothing with a shorter longer side reaches the count (the most square lot).
        const auto longer = [](const LotDef& x) {
          return std::max(parking::lot_size(x).width, parking::lot_size(x).height);
        };
        LotDef x = d;
        for (x.aisles = 1; 3 * x.aisles < longer(d); ++x.aisles) {
          for (x.bays_per_side = 1; parking::lot_size(x).height < longer(d); ++x.bays_per_side) {
            if (valid(x)) {
              EXPECT_LT(parking::lot_size(x).bays, bays) << what << ": " << parking::lot_options(x);
            }
          }
        }
        // One dimension given: the least value of the other.
        r.aisles = d.aisles + 1;
        const LotDef per_side = parking::choose_layout(r);
        EXPECT_EQ(per_side.aisles, d.aisles + 1);
        EXPECT_GE(parking::lot_size(per_side).bays, bays);
        x = per_side;
        --x.bays_per_side;
        if (x.bays_per_side > 0) {
          EXPECT_LT(parking::lot_size(x).bays, bays) << what;
        }
        r.aisles.reset();
        r.bays_per_side = 3;
        const LotDef aisles = parking::choose_layout(r);
        EXPECT_EQ(aisles.bays_per_side, 3);
        EXPECT_GE(parking::lot_size(aisles).bays, bays);
        x = aisles;
        --x.aisles;
        if (valid(x)) {  // else already the least aisle count of the layout
          EXPECT_LT(parking::lot_size(x).bays, bays) << what;
        }
      }
    }
  }
}

// ---- parking/README.md, shipped lots and scenarios -------------------------------

class ParkingLayoutsCli : public testing::CliTest {};

TEST_F(ParkingLayoutsCli, TheReadmePicturesAreWhatTheGeneratorWrites) {
  // Every "`afada parking generate OPTIONS`:" followed by a picture: the first word
  // of each line of the picture is a grid row.
  const std::string readme = slurp(kSource / "parking/README.md");
  const std::string lead = "`afada parking generate ";
  int pictures = 0;
  for (std::size_t at = readme.find(lead); at != std::string::npos; at = readme.find(lead, at + 1)) {
    const std::size_t from = at + lead.size();
    const std::string tail = "`:\n\n```\n";
    const std::size_t end = readme.find(tail, from);
    if (end == std::string::npos || readme.find('`', from) != end) continue;
    std::string options = readme.substr(from, end - from);
    std::replace(options.begin(), options.end(), '\n', ' ');  // wrapped in the text
    const std::size_t open = end + tail.size();
    std::istringstream block(readme.substr(open, readme.find("```", open) - open));
    std::vector<std::string> picture;
    for (std::string line; std::getline(block, line);) picture.push_back(line.substr(0, line.find(' ')));
    const fs::path out = dir_ / fmt::format("picture{}.map", pictures++);
    const CliResult r = afada("parking generate " + options + " -q --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << options << ": " << r.err;
    EXPECT_EQ(grid_rows(slurp(out)), picture) << options;
  }
  EXPECT_GE(pictures, 5);  // one-way, two-way, mixed, comb, single access
}

struct ShippedLot {
  const char* stem;
  LotLayout layout;
  int aisles;  // 0: any
  int min_bays, max_bays;
  std::size_t entries, exits;
  bool single;
};

TEST(ParkingLayouts, ShippedLotsAreWhatTheyAreSaidToBe) {
  const std::vector<ShippedLot> lots = {
      {"comb-48", LotLayout::Comb, 4, 48, 48, 1, 1, false},
      {"comb-216", LotLayout::Comb, 12, 216, 216, 1, 1, false},
      {"single-30", LotLayout::Comb, 0, 28, 34, 1, 1, true},
      {"two-way-200", LotLayout::TwoWay, 0, 200, 210, 2, 2, false},
      {"mixed-200", LotLayout::Mixed, 0, 200, 210, 2, 2, false},
  };
  for (const ShippedLot& lot : lots) {
    const fs::path file = kSource / "parking" / (std::string(lot.stem) + ".map");
    const GridMap m = GridMap::read(file);
    const Ports p = ports_of(m);
    EXPECT_GE(p.bays.size(), static_cast<std::size_t>(lot.min_bays)) << file;
    EXPECT_LE(p.bays.size(), static_cast<std::size_t>(lot.max_bays)) << file;
    if (lot.aisles > 0) {
      EXPECT_EQ(m.width(), 3 * lot.aisles) << file;
    }
    EXPECT_EQ(p.entries.size(), lot.entries) << file;
    EXPECT_EQ(p.exits.size(), lot.exits) << file;
    EXPECT_EQ(p.entries == p.exits, lot.single) << file;
    if (lot.layout == LotLayout::Comb && !lot.single) {
      EXPECT_EQ(p.entries.front().x, 0) << file;            // west
      EXPECT_EQ(p.exits.front().x, m.width() - 1) << file;  // east
    }
    EXPECT_EQ(joined(reach_problems(m)), "") << file;
    EXPECT_EQ(joined(direction_problems(m, lot.layout)), "") << file;
    EXPECT_TRUE(fs::exists(kSource / "parking/sumo" / (std::string(lot.stem) + ".net.xml"))) << lot.stem;
    // Its scenario loads, on this lot, with the vehicles of its Poisson demand.
    const Scenario s = read_scenario(kSource / "scenarios" / fmt::format("parking-{}.yaml", lot.stem));
    EXPECT_EQ(s.map.width(), m.width()) << lot.stem;
    EXPECT_EQ(ports_of(s.map).bays.size(), p.bays.size()) << lot.stem;
    EXPECT_GT(s.vehicles.size(), 10U) << lot.stem;
  }
}

// ---- the command line -------------------------------------------------------------

TEST_F(ParkingLayoutsCli, HelpListsTheLayoutOptions) {
  const CliResult r = afada("parking generate --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* word : {"--layout", "--access", "--road-bays", "one-way", "two-way", "mixed", "comb", "single"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r.out;
  }
}

TEST_F(ParkingLayoutsCli, DefaultsAreTheOneWayLot) {
  const fs::path a = dir_ / "a.map", b = dir_ / "b.map";
  ASSERT_EQ(afada("parking generate --bays 200 --entries 2 --exits 2 -q --out " + a.string()).exit_code, 0);
  ASSERT_EQ(afada("parking generate --layout one-way --access separate --bays 200 --entries 2 --exits 2 -q --out " +
                  b.string())
                .exit_code,
            0);
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_EQ(slurp(a), slurp(kSource / "parking/lot-200.map"));
}

TEST_F(ParkingLayoutsCli, WritesEachLayoutAndItsRebuildingOptions) {
  for (const char* args : {"--layout two-way --bays 100 --entries 2 --exits 2", "--layout mixed --bays 100",
                           "--layout comb --bays 100 --road-bays", "--layout comb --access single --bays 30",
                           "--layout two-way --access single --bays 60", "--layout mixed --access single --bays 60"}) {
    const fs::path out = dir_ / "lot.map";
    const CliResult r = afada(std::string("parking generate ") + args + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << args << ": " << r.err;
    const std::string text = slurp(out);
    const GridMap m = GridMap::read(out);
    EXPECT_GE(ports_of(m).bays.size(), 30U) << args;
    EXPECT_EQ(joined(reach_problems(m)), "") << args;
    // The comment's options rebuild the same bytes.
    const std::string marker = "# generated by: afada parking generate ";
    const std::size_t from = text.find(marker) + marker.size();
    const std::string options = text.substr(from, text.find('\n', from) - from);
    EXPECT_NE(r.out.find(options), std::string::npos) << r.out;
    const fs::path again = dir_ / "again.map";
    ASSERT_EQ(afada("parking generate " + options + " -q --out " + again.string()).exit_code, 0) << options;
    EXPECT_EQ(slurp(again), text) << options;
  }
}

TEST_F(ParkingLayoutsCli, BadCombinationsExitTwoNamingTheOption) {
  const fs::path out = dir_ / "lot.map";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--layout diagonal --bays 10", "--layout diagonal: expected one-way, two-way, mixed or comb"},
      {"--access both --bays 10", "--access both: expected separate or single"},
      {"--access single --bays 10", "--access single: the one-way lot has no two-way cell"},
      {"--layout two-way --road-bays --bays 10", "--road-bays: only the comb lot has a road"},
      {"--layout comb --block 5 --bays 10", "--block 5: the comb lot has no cross-aisles"},
      {"--layout comb --entries 2 --bays 10", "--entries 2: the comb lot has one entry"},
      {"--layout comb --exits 2 --bays 10", "--exits 2: the comb lot has one exit"},
      {"--layout comb --aisles 0 --bays-per-side 3", "--aisles 0: expected at least 1"},
      {"--layout comb --aisles 2 --bays-per-side 0", "--bays-per-side 0: expected at least 1"},
      {"--layout two-way --access single --entries 2 --bays 50", "--entries 2: with --access single"},
      {"--layout mixed --access single --exits 3 --bays 50", "--exits 3: with --access single"},
      {"--layout mixed --aisles 1 --bays-per-side 3", "--aisles 1: expected at least 2"},
      {"--layout two-way --aisles 1 --bays-per-side 3", "--aisles 1: expected at least 2"},
      {"--layout two-way --aisles 3 --bays-per-side 2 --exits 2", "--exits 2: expected 1 to 1"},
      {"--layout mixed --aisles 3 --bays-per-side 2 --entries 3", "--entries 3: expected 1 to 2"},
      {"--layout two-way --bays 10 --block 0", "--block 0"},
      {"--layout comb --aisles 2 --bays-per-side 3 --bays 100", "give only 12 bays"},
      {"--layout comb --aisles 2000 --bays-per-side 3", "exceed 4096"},
      {"--layout comb --bays 100000000", "no lot of at most 4096"},
  };
  for (const auto& [args, message] : cases) {
    const CliResult r = afada("parking generate " + args + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
}  // namespace afada
