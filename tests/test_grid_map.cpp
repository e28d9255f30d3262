// GridMap: reading movingai maps unchanged, the afada map format, the movement rule
// (one-way exits and parking bays), the afada-format writer, and InputError messages
// that name the source, the 1-based line and what was expected.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/grid_map.hpp"
#include "core/input_error.hpp"

namespace afada {
namespace {

constexpr Direction N = Direction::North;
constexpr Direction E = Direction::East;
constexpr Direction S = Direction::South;
constexpr Direction W = Direction::West;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

DirectionSet dirs(std::initializer_list<Direction> ds) {
  DirectionSet s;
  for (Direction d : ds) s.insert(d);
  return s;
}

// What a parse failure looked like; `thrown` is false when nothing (or something
// other than InputError) was thrown.
struct Failure {
  bool thrown = false;
  std::string source;
  int line = -1;
  std::string what;
};

template <typename F>
Failure failure_of(F&& f) {
  Failure out;
  try {
    f();
  } catch (const InputError& e) {
    out.thrown = true;
    out.source = e.source();
    out.line = e.line();
    out.what = e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected afada::InputError, got another exception: " << e.what();
  } catch (...) {
    ADD_FAILURE() << "expected afada::InputError, got a non-standard exception";
  }
  return out;
}

Failure parse_failure(const std::string& text, const std::string& source = "bad.map") {
  return failure_of([&] { (void)GridMap::parse(text, source); });
}

// Asserts that parsing `text` fails at `line` with a message containing `phrase`,
// and that the message is prefixed "source:line:".
void expect_parse_error(const std::string& text, int line, const std::string& phrase,
                        const std::string& source = "bad.map") {
  SCOPED_TRACE("input:\n" + text);
  const Failure f = parse_failure(text, source);
  ASSERT_TRUE(f.thrown) << "no InputError was thrown";
  EXPECT_EQ(f.source, source);
  EXPECT_EQ(f.line, line);
  const std::string prefix = source + ":" + std::to_string(line) + ": ";
  EXPECT_EQ(f.what.rfind(prefix, 0), 0U) << "message '" << f.what << "' does not start with '" << prefix << "'";
  EXPECT_NE(f.what.find(phrase), std::string::npos) << "message '" << f.what << "' lacks '" << phrase << "'";
}

void expect_same_specs(const GridMap& a, const GridMap& b) {
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      SCOPED_TRACE(to_string({x, y}));
      const CellSpec& sa = a.at({x, y});
      const CellSpec& sb = b.at({x, y});
      EXPECT_EQ(sa.kind, sb.kind);
      EXPECT_EQ(sa.exits, sb.exits);
      EXPECT_EQ(sa.entry, sb.entry);
      EXPECT_EQ(sa.exit, sb.exit);
      EXPECT_EQ(sa.may_fail, sb.may_fail);
    }
  }
  EXPECT_EQ(a.names(), b.names());
  EXPECT_EQ(a.cell_count(), b.cell_count());
}

// A small afada header for `rows`.
std::string afada_map(const std::vector<std::string>& rows, const std::string& directives = "") {
  std::string s = "type afada\nheight " + std::to_string(rows.size()) + "\nwidth " +
                  std::to_string(rows.empty() ? 0 : rows[0].size()) + "\nmap\n";
  for (const std::string& r : rows) s += r + "\n";
  return s + directives;
}

// ---------------------------------------------------------------- InputError

TEST(InputError, MessageNamesSourceAndLine) {
  const InputError e("maps/x.map", 7, "expected a digit");
  EXPECT_STREQ(e.what(), "maps/x.map:7: expected a digit");
  EXPECT_EQ(e.source(), "maps/x.map");
  EXPECT_EQ(e.line(), 7);
}

TEST(InputError, LineZeroMeansNoLine) {
  const InputError e("--seed", 0, "expected a whole number");
  EXPECT_STREQ(e.what(), "--seed: expected a whole number");
  EXPECT_EQ(e.line(), 0);
}

TEST(InputError, IsARuntimeError) { EXPECT_THROW(throw InputError("a", 1, "b"), std::runtime_error); }

// ---------------------------------------------------------------- shipped maps

struct ShippedMap {
  const char* file;
  int width;
  int height;
  std::size_t cells;
};

class ShippedMaps : public ::testing::TestWithParam<ShippedMap> {};

TEST_P(ShippedMaps, ReadUnchanged) {
  const ShippedMap& p = GetParam();
  const std::string path = std::string(AFADA_SOURCE_DIR) + "/networks/" + p.file;
  const GridMap m = GridMap::read(path);
  EXPECT_EQ(m.format(), GridMap::Format::MovingAi);
  EXPECT_EQ(m.width(), p.width);
  EXPECT_EQ(m.height(), p.height);
  EXPECT_EQ(m.slot_count(), static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height));
  EXPECT_EQ(m.cell_count(), p.cells);
  EXPECT_EQ(m.name(), std::filesystem::path(p.file).stem().string());
  EXPECT_TRUE(m.names().empty());

  // Every slot agrees with the raw text: x = column from the left, y = row from the top.
  std::istringstream in(slurp(path));
  std::string line;
  for (int i = 0; i < 4; ++i) std::getline(in, line);
  std::size_t counted = 0;
  for (int y = 0; y < p.height; ++y) {
    ASSERT_TRUE(static_cast<bool>(std::getline(in, line)));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ASSERT_EQ(line.size(), static_cast<std::size_t>(p.width));
    for (int x = 0; x < p.width; ++x) {
      const char c = line[static_cast<std::size_t>(x)];
      const bool passable = c == '.' || c == 'G' || c == 'S';
      counted += passable ? 1U : 0U;
      const CellSpec& s = m.at({x, y});
      ASSERT_EQ(m.has_cell({x, y}), passable) << "at " << to_string({x, y}) << " char " << c;
      ASSERT_EQ(s.kind, passable ? CellKind::Open : CellKind::Blocked);
      if (passable) {
        ASSERT_EQ(s.exits, DirectionSet::all());
      }
      ASSERT_FALSE(s.entry || s.exit || s.may_fail);
      ASSERT_EQ(m.position_of(m.id_of({x, y})), (Position{x, y}));
    }
  }
  EXPECT_EQ(counted, p.cells);
}

TEST_P(ShippedMaps, RoundTripThroughAfadaText) {
  const ShippedMap& p = GetParam();
  const GridMap m = GridMap::read(std::string(AFADA_SOURCE_DIR) + "/networks/" + p.file);
  const GridMap back = GridMap::parse(m.to_afada_text(), p.file);
  EXPECT_EQ(back.format(), GridMap::Format::Afada);
  expect_same_specs(m, back);
}

INSTANTIATE_TEST_SUITE_P(Networks, ShippedMaps,
                         ::testing::Values(ShippedMap{"random-32-32-10.map", 32, 32, 922},
                                           ShippedMap{"room-32-32-4.map", 32, 32, 682},
                                           ShippedMap{"maze-32-32-2.map", 32, 32, 666},
                                           ShippedMap{"den312d.map", 65, 81, 2445},
                                           ShippedMap{"warehouse-10-20-10-2-1.map", 161, 63, 5699}),
                         [](const ::testing::TestParamInfo<ShippedMap>& param_info) {
                           std::string n = std::filesystem::path(param_info.param.file).stem().string();
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

// ---------------------------------------------------------------- movingai format

TEST(GridMapMovingAi, PassableAndBlockedCharacters) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/tiny-octile.map");
  EXPECT_EQ(m.name(), "tiny-octile");
  EXPECT_EQ(m.format(), GridMap::Format::MovingAi);
  ASSERT_EQ(m.width(), 5);
  ASSERT_EQ(m.height(), 2);
  // Row 0 ".GS@O", row 1 "TW...".
  const std::vector<Position> open{{0, 0}, {1, 0}, {2, 0}, {2, 1}, {3, 1}, {4, 1}};
  const std::vector<Position> blocked{{3, 0}, {4, 0}, {0, 1}, {1, 1}};
  for (Position p : open) {
    EXPECT_TRUE(m.has_cell(p)) << to_string(p);
    EXPECT_EQ(m.at(p).kind, CellKind::Open) << to_string(p);
    EXPECT_EQ(m.at(p).exits, DirectionSet::all()) << to_string(p);
  }
  for (Position p : blocked) {
    EXPECT_FALSE(m.has_cell(p)) << to_string(p);
    EXPECT_EQ(m.at(p).kind, CellKind::Blocked) << to_string(p);
  }
  EXPECT_EQ(m.cell_count(), 6U);
}

TEST(GridMapMovingAi, CoordinatesAreColumnThenRowFromTopLeft) {
  // Only (2,0) and (0,1) are cells: x is the column, y the row from the top.
  const GridMap m = GridMap::parse("type octile\nheight 2\nwidth 3\nmap\n@@.\n.@@\n", "xy.map");
  EXPECT_TRUE(m.has_cell({2, 0}));
  EXPECT_TRUE(m.has_cell({0, 1}));
  EXPECT_FALSE(m.has_cell({0, 2}));  // outside: there is no third row
  EXPECT_FALSE(m.has_cell({1, 0}));
  EXPECT_FALSE(m.has_cell({0, 0}));
  EXPECT_FALSE(m.has_cell({1, 1}));
  EXPECT_FALSE(m.has_cell({2, 1}));
  EXPECT_EQ(m.id_of({2, 0}).value, 2U);
  EXPECT_EQ(m.id_of({0, 1}).value, 3U);
  EXPECT_EQ(m.position_of(CellId{5}), (Position{2, 1}));
  EXPECT_FALSE(m.inside({3, 0}));
  EXPECT_FALSE(m.inside({-1, 0}));
  EXPECT_FALSE(m.inside({0, -1}));
  EXPECT_TRUE(m.inside({2, 1}));
  EXPECT_EQ(m.cell_count(), 2U);
  EXPECT_EQ(m.name(), "xy");
}

TEST(GridMapMovingAi, HeaderOrderAndTrailingBlankLines) {
  const GridMap m = GridMap::parse("type octile\nwidth 2\nheight 1\nmap\n.@\n\n\n", "w.map");
  EXPECT_EQ(m.width(), 2);
  EXPECT_EQ(m.height(), 1);
  EXPECT_TRUE(m.has_cell({0, 0}));
  EXPECT_FALSE(m.has_cell({1, 0}));
}

TEST(GridMapMovingAi, CrLfLineEndingsAccepted) {
  const std::string lf = "type octile\nheight 2\nwidth 3\nmap\n.@.\nG.T\n";
  std::string crlf;
  for (char c : lf) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const GridMap a = GridMap::parse(lf, "a.map");
  const GridMap b = GridMap::parse(crlf, "a.map");
  expect_same_specs(a, b);
  EXPECT_EQ(b.cell_count(), 4U);
}

TEST(GridMapMovingAi, NoTrailingNewlineAccepted) {
  const GridMap m = GridMap::parse("type octile\nheight 1\nwidth 2\nmap\n.S", "t.map");
  EXPECT_EQ(m.cell_count(), 2U);
}

// ---------------------------------------------------------------- afada format

TEST(GridMapAfada, OneWayCharacters) {
  const GridMap m = GridMap::parse(afada_map({"^>v<"}), "oneway.map");
  EXPECT_EQ(m.format(), GridMap::Format::Afada);
  EXPECT_EQ(m.at({0, 0}).exits, DirectionSet::only(N));
  EXPECT_EQ(m.at({1, 0}).exits, DirectionSet::only(E));
  EXPECT_EQ(m.at({2, 0}).exits, DirectionSet::only(S));
  EXPECT_EQ(m.at({3, 0}).exits, DirectionSet::only(W));
  for (int x = 0; x < 4; ++x) EXPECT_EQ(m.at({x, 0}).kind, CellKind::Open);
}

TEST(GridMapAfada, MovingAiCharactersStillWork) {
  const GridMap m = GridMap::parse(afada_map({".GS@OTWP"}), "mixed.map");
  for (int x = 0; x < 3; ++x) {
    EXPECT_EQ(m.at({x, 0}).kind, CellKind::Open);
    EXPECT_EQ(m.at({x, 0}).exits, DirectionSet::all());
  }
  for (int x = 3; x < 7; ++x) EXPECT_EQ(m.at({x, 0}).kind, CellKind::Blocked);
  EXPECT_EQ(m.at({7, 0}).kind, CellKind::Bay);
  EXPECT_EQ(m.at({7, 0}).exits, DirectionSet::all());
  EXPECT_EQ(m.cell_count(), 4U);
}

TEST(GridMapAfada, DemoParkingFixture) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/demo-parking.map");
  EXPECT_EQ(m.name(), "demo-parking");
  EXPECT_EQ(m.format(), GridMap::Format::Afada);
  ASSERT_EQ(m.width(), 4);
  ASSERT_EQ(m.height(), 4);
  EXPECT_EQ(m.cell_count(), 16U);
  for (int y = 0; y < 4; ++y) {
    EXPECT_EQ(m.at({0, y}).kind, CellKind::Bay);
    EXPECT_EQ(m.at({3, y}).kind, CellKind::Bay);
    EXPECT_EQ(m.at({1, y}).exits, DirectionSet::only(y == 0 ? E : N));
    EXPECT_EQ(m.at({2, y}).exits, DirectionSet::only(S));
  }
  int entries = 0;
  int exits = 0;
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      entries += m.at({x, y}).entry ? 1 : 0;
      exits += m.at({x, y}).exit ? 1 : 0;
      EXPECT_FALSE(m.at({x, y}).may_fail);
    }
  }
  EXPECT_EQ(entries, 1);
  EXPECT_EQ(exits, 1);
  EXPECT_TRUE(m.at({1, 3}).entry);
  EXPECT_TRUE(m.at({2, 3}).exit);
  EXPECT_FALSE(m.at({1, 3}).exit);
  EXPECT_FALSE(m.at({2, 3}).entry);
}

TEST(GridMapAfada, EveryDirective) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/features.map");
  // .>vP
  // .@^.
  // GS<<
  EXPECT_EQ(m.name(), "features");
  EXPECT_EQ(m.cell_count(), 11U);
  EXPECT_EQ(m.names().size(), 2U);
  EXPECT_EQ(m.named("gate"), (Position{0, 0}));
  EXPECT_EQ(m.named("dock-1"), (Position{3, 0}));
  EXPECT_EQ(m.named("Gate"), std::nullopt);
  EXPECT_EQ(m.named("missing"), std::nullopt);

  EXPECT_TRUE(m.at({0, 2}).entry);
  EXPECT_FALSE(m.at({0, 2}).exit);
  EXPECT_TRUE(m.at({1, 2}).exit);
  EXPECT_FALSE(m.at({1, 2}).entry);
  EXPECT_TRUE(m.at({3, 2}).may_fail);
  EXPECT_EQ(m.at({3, 2}).exits, DirectionSet::only(W));  // may-fail keeps the char's exits

  EXPECT_EQ(m.at({0, 1}).exits, dirs({N, E}));
  EXPECT_EQ(m.at({0, 1}).kind, CellKind::Open);
  EXPECT_TRUE(m.at({3, 1}).exits.empty());
  EXPECT_EQ(m.at({3, 1}).kind, CellKind::Open);
  EXPECT_EQ(m.at({3, 0}).kind, CellKind::Bay);
  EXPECT_EQ(m.at({3, 0}).exits, DirectionSet::only(W));

  // Untouched cells keep their character's spec and no flags.
  EXPECT_EQ(m.at({0, 0}).exits, DirectionSet::all());
  EXPECT_EQ(m.at({1, 0}).exits, DirectionSet::only(E));
  int flagged = 0;
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) {
      const CellSpec& s = m.at({x, y});
      flagged += (s.entry ? 1 : 0) + (s.exit ? 1 : 0) + (s.may_fail ? 1 : 0);
    }
  }
  EXPECT_EQ(flagged, 3);
}

TEST(GridMapAfada, ExitsDirectiveReplacesTheCharactersExits) {
  const GridMap m = GridMap::parse(afada_map({">."}, "exits 0 0 SWN\nexits 1 0 WW\n"), "x.map");
  EXPECT_EQ(m.at({0, 0}).exits, dirs({N, S, W}));
  EXPECT_FALSE(m.at({0, 0}).exits.contains(E));
  EXPECT_EQ(m.at({1, 0}).exits, DirectionSet::only(W));
}

TEST(GridMapAfada, DirectivesMayBeIndentedAndSpacedOut) {
  const GridMap m = GridMap::parse(afada_map({".."}, "  entry   1  0  \n\t# tabbed comment\n#nospace\n"), "x.map");
  EXPECT_TRUE(m.at({1, 0}).entry);
}

TEST(GridMapAfada, CrLfLineEndingsAccepted) {
  const std::string lf = slurp(AFADA_TEST_DATA_DIR "/features.map");
  ASSERT_FALSE(lf.empty());
  std::string crlf;
  for (char c : lf) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const GridMap a = GridMap::parse(lf, "features.map");
  const GridMap b = GridMap::parse(crlf, "features.map");
  expect_same_specs(a, b);
  EXPECT_EQ(b.named("dock-1"), (Position{3, 0}));
}

// ---------------------------------------------------------------- movement rule

TEST(GridMapMoves, OpenGridAllowsEveryInsideMove) {
  const GridMap m = GridMap::open_grid(3, 2);
  EXPECT_EQ(m.width(), 3);
  EXPECT_EQ(m.height(), 2);
  EXPECT_EQ(m.cell_count(), 6U);
  EXPECT_EQ(m.slot_count(), 6U);
  EXPECT_TRUE(m.names().empty());
  int allowed = 0;
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      EXPECT_EQ(m.at({x, y}).kind, CellKind::Open);
      EXPECT_EQ(m.at({x, y}).exits, DirectionSet::all());
      for (Direction d : kDirections) {
        const bool expect = m.inside(step({x, y}, d));
        EXPECT_EQ(m.can_move({x, y}, d), expect) << to_string({x, y}) << " " << direction_letter(d);
        allowed += m.can_move({x, y}, d) ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(allowed, 14);  // 7 adjacent pairs, both ways
}

TEST(GridMapMoves, BlockedCellsNeitherLeaveNorReceive) {
  const GridMap m = GridMap::parse("type octile\nheight 1\nwidth 3\nmap\n.@.\n", "b.map");
  EXPECT_FALSE(m.can_move({0, 0}, E));
  EXPECT_FALSE(m.can_move({2, 0}, W));
  EXPECT_FALSE(m.can_move({1, 0}, E));
  EXPECT_FALSE(m.can_move({1, 0}, W));
  EXPECT_FALSE(m.can_move({0, 0}, W));  // off the grid
}

TEST(GridMapMoves, OneWayCellsLeaveOnlyInTheirDirection) {
  // .^.
  // <.>
  // .v.
  const GridMap m = GridMap::parse(afada_map({".^.", "<.>", ".v."}), "ow.map");
  EXPECT_TRUE(m.can_move({1, 1}, N));
  EXPECT_TRUE(m.can_move({1, 1}, E));
  EXPECT_TRUE(m.can_move({1, 1}, S));
  EXPECT_TRUE(m.can_move({1, 1}, W));
  // The '^' at (1,0) points off the grid; it cannot go anywhere.
  for (Direction d : kDirections) EXPECT_FALSE(m.can_move({1, 0}, d)) << direction_letter(d);
  EXPECT_FALSE(m.can_move({0, 1}, E));
  EXPECT_FALSE(m.can_move({0, 1}, N));
  EXPECT_FALSE(m.can_move({0, 1}, S));
  EXPECT_FALSE(m.can_move({2, 1}, W));
  EXPECT_FALSE(m.can_move({1, 2}, N));
  // Two-way corners may enter one-way cells from any side.
  EXPECT_TRUE(m.can_move({0, 0}, E));
  EXPECT_TRUE(m.can_move({0, 0}, S));
  EXPECT_TRUE(m.can_move({2, 2}, W));
}

TEST(GridMapMoves, OneWayChainIsDirected) {
  const GridMap m = GridMap::parse(afada_map({">>v", "^@v", "^<<"}), "ring.map");
  EXPECT_TRUE(m.can_move({0, 0}, E));
  EXPECT_FALSE(m.can_move({1, 0}, W));
  EXPECT_TRUE(m.can_move({2, 0}, S));
  EXPECT_FALSE(m.can_move({2, 1}, N));
  EXPECT_TRUE(m.can_move({2, 2}, W));
  EXPECT_TRUE(m.can_move({0, 2}, N));
  EXPECT_FALSE(m.can_move({0, 1}, S));
}

TEST(GridMapMoves, BayEnteredFromAnyAdjacentNonBay) {
  // (1,y) points north; (2,y) points south: neither's exits include the bays at
  // x = 0 and x = 3, yet both may enter them.
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/demo-parking.map");
  for (int y = 0; y < 4; ++y) {
    EXPECT_TRUE(m.can_move({1, y}, W)) << y;
    EXPECT_TRUE(m.can_move({2, y}, E)) << y;
    // Bays lead out to their non-bay neighbours (their exits are all four).
    EXPECT_TRUE(m.can_move({0, y}, E)) << y;
    EXPECT_TRUE(m.can_move({3, y}, W)) << y;
  }
  // The aisles themselves stay one-way.
  EXPECT_TRUE(m.can_move({1, 3}, N));
  EXPECT_FALSE(m.can_move({1, 2}, S));
  EXPECT_FALSE(m.can_move({1, 1}, E));
  EXPECT_TRUE(m.can_move({1, 0}, E));
  EXPECT_FALSE(m.can_move({2, 0}, W));
  EXPECT_TRUE(m.can_move({2, 0}, S));
  EXPECT_FALSE(m.can_move({2, 3}, N));
}

TEST(GridMapMoves, BaysNeverLeadToBays) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/demo-parking.map");
  for (int y = 0; y < 3; ++y) {
    EXPECT_FALSE(m.can_move({0, y}, S)) << y;
    EXPECT_FALSE(m.can_move({0, y + 1}, N)) << y;
    EXPECT_FALSE(m.can_move({3, y}, S)) << y;
    EXPECT_FALSE(m.can_move({3, y + 1}, N)) << y;
  }
  const GridMap row = GridMap::parse(afada_map({"PP"}), "pp.map");
  EXPECT_FALSE(row.can_move({0, 0}, E));
  EXPECT_FALSE(row.can_move({1, 0}, W));
}

TEST(GridMapMoves, BayLeavesOnlyThroughItsExits) {
  // .P.   bay with exits W only
  const GridMap m = GridMap::parse(afada_map({".P.", "..."}, "exits 1 0 W\n"), "bay.map");
  EXPECT_TRUE(m.can_move({1, 0}, W));
  EXPECT_FALSE(m.can_move({1, 0}, E));
  EXPECT_FALSE(m.can_move({1, 0}, S));
  // It is still entered from all three neighbours.
  EXPECT_TRUE(m.can_move({0, 0}, E));
  EXPECT_TRUE(m.can_move({2, 0}, W));
  EXPECT_TRUE(m.can_move({1, 1}, N));
}

TEST(GridMapMoves, CellWithNoExitsMayStillEnterABay) {
  const GridMap m = GridMap::parse(afada_map({".P", ".."}, "exits 0 0 -\n"), "x.map");
  EXPECT_TRUE(m.can_move({0, 0}, E));   // into the bay
  EXPECT_FALSE(m.can_move({0, 0}, S));  // but nowhere else
}

TEST(GridMapMoves, MoveAllowedOnSpecs) {
  const CellSpec open{CellKind::Open, DirectionSet::all()};
  const CellSpec north{CellKind::Open, DirectionSet::only(N)};
  const CellSpec none{CellKind::Open, DirectionSet{}};
  const CellSpec bay{CellKind::Bay, DirectionSet::all()};
  const CellSpec bay_west{CellKind::Bay, DirectionSet::only(W)};
  const CellSpec blocked{};

  for (Direction d : kDirections) {
    EXPECT_TRUE(GridMap::move_allowed(open, open, d));
    EXPECT_EQ(GridMap::move_allowed(north, open, d), d == N);
    EXPECT_FALSE(GridMap::move_allowed(none, open, d));
    EXPECT_TRUE(GridMap::move_allowed(north, bay, d));
    EXPECT_TRUE(GridMap::move_allowed(none, bay, d));
    EXPECT_FALSE(GridMap::move_allowed(bay, bay, d));
    EXPECT_FALSE(GridMap::move_allowed(bay, bay_west, d));
    EXPECT_TRUE(GridMap::move_allowed(bay, north, d));
    EXPECT_EQ(GridMap::move_allowed(bay_west, open, d), d == W);
    EXPECT_FALSE(GridMap::move_allowed(open, blocked, d));
    EXPECT_FALSE(GridMap::move_allowed(blocked, open, d));
    EXPECT_FALSE(GridMap::move_allowed(blocked, bay, d));
    EXPECT_FALSE(GridMap::move_allowed(bay, blocked, d));
  }
}

TEST(GridMapMoves, SpecForAddedCell) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/features.map");
  // A map cell keeps its own spec, flags included.
  const CellSpec e = m.spec_for_added_cell({0, 2});
  EXPECT_EQ(e.kind, CellKind::Open);
  EXPECT_TRUE(e.entry);
  const CellSpec one_way = m.spec_for_added_cell({1, 0});
  EXPECT_EQ(one_way.exits, DirectionSet::only(E));
  const CellSpec bay = m.spec_for_added_cell({3, 0});
  EXPECT_EQ(bay.kind, CellKind::Bay);
  EXPECT_EQ(bay.exits, DirectionSet::only(W));
  EXPECT_TRUE(m.spec_for_added_cell({3, 2}).may_fail);
  // A blocked slot, or one outside the grid, gets an ordinary two-way cell.
  for (Position p : {Position{1, 1}, Position{4, 0}, Position{-1, -1}}) {
    const CellSpec s = m.spec_for_added_cell(p);
    EXPECT_EQ(s.kind, CellKind::Open) << to_string(p);
    EXPECT_EQ(s.exits, DirectionSet::all()) << to_string(p);
    EXPECT_FALSE(s.entry || s.exit || s.may_fail) << to_string(p);
  }
}

// ---------------------------------------------------------------- writer

TEST(GridMapWriter, RoundTripOfEveryFeature) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/features.map");
  const std::string text = m.to_afada_text();
  EXPECT_EQ(text.rfind("type afada\nheight 3\nwidth 4\nmap\n", 0), 0U) << text;
  const GridMap back = GridMap::parse(text, "features.map");
  EXPECT_EQ(back.format(), GridMap::Format::Afada);
  EXPECT_EQ(back.name(), "features");
  expect_same_specs(m, back);
  // And writing again gives the same text.
  EXPECT_EQ(back.to_afada_text(), text);
}

TEST(GridMapWriter, RoundTripOfDemoParking) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/demo-parking.map");
  const std::string text = m.to_afada_text();
  EXPECT_NE(text.find("\nP>vP\nP^vP\nP^vP\nP^vP\n"), std::string::npos) << text;
  expect_same_specs(m, GridMap::parse(text, "demo-parking.map"));
}

TEST(GridMapWriter, RoundTripOfOpenGrid) {
  const GridMap m = GridMap::open_grid(5, 3);
  const GridMap back = GridMap::parse(m.to_afada_text(), "open.map");
  expect_same_specs(m, back);
  EXPECT_EQ(back.cell_count(), 15U);
}

TEST(GridMapWriter, UnusualExitSetsSurvive) {
  // Every one of the 16 exit sets on an open cell, and on a bay.
  std::string directives;
  for (unsigned bits = 0; bits < 16; ++bits) {
    std::string letters;
    for (Direction d : kDirections) {
      if ((bits & (1U << index(d))) != 0) letters += direction_letter(d);
    }
    if (letters.empty()) letters = "-";
    directives += "exits " + std::to_string(bits) + " 0 " + letters + "\n";
    directives += "exits " + std::to_string(bits) + " 1 " + letters + "\n";
  }
  const GridMap m = GridMap::parse(afada_map({std::string(16, '.'), std::string(16, 'P')}, directives), "sets.map");
  for (int x = 0; x < 16; ++x) {
    EXPECT_EQ(m.at({x, 0}).exits.bits(), static_cast<std::uint8_t>(x));
    EXPECT_EQ(m.at({x, 1}).exits.bits(), static_cast<std::uint8_t>(x));
  }
  expect_same_specs(m, GridMap::parse(m.to_afada_text(), "sets.map"));
}

TEST(GridMapWriter, ShippedCharactersNormalised) {
  const GridMap m = GridMap::read(AFADA_TEST_DATA_DIR "/tiny-octile.map");
  const std::string text = m.to_afada_text();
  EXPECT_EQ(text, "type afada\nheight 2\nwidth 5\nmap\n...@@\n@@...\n");
}

// ---------------------------------------------------------------- errors

TEST(GridMapErrors, EmptyFile) {
  expect_parse_error("", 1, "unexpected end of file, expected 'type octile' or 'type afada'");
}

TEST(GridMapErrors, MissingTypeLine) {
  expect_parse_error("height 2\nwidth 2\nmap\n..\n..\n", 1, "expected 'type octile' or 'type afada', found 'height 2'");
  expect_parse_error("type\nheight 2\n", 1, "expected 'type octile' or 'type afada'");
  expect_parse_error("\ntype octile\n", 1, "expected 'type octile' or 'type afada'");
}

TEST(GridMapErrors, UnknownType) {
  expect_parse_error("type hexagonal\nheight 2\nwidth 2\nmap\n..\n..\n", 1,
                     "unknown map type 'hexagonal', expected 'octile' (movingai) or 'afada'");
}

TEST(GridMapErrors, BadHeightOrWidthValue) {
  expect_parse_error("type octile\nheight x\nwidth 2\nmap\n", 2,
                     "expected a whole number from 1 to 4096 after 'height', found 'x'");
  expect_parse_error("type octile\nheight 0\nwidth 2\nmap\n", 2,
                     "expected a whole number from 1 to 4096 after 'height'");
  expect_parse_error("type octile\nheight -3\nwidth 2\nmap\n", 2, "after 'height', found '-3'");
  expect_parse_error("type octile\nheight 12abc\nwidth 2\nmap\n", 2, "after 'height', found '12abc'");
  expect_parse_error("type octile\nheight 2\nwidth 4097\nmap\n", 3,
                     "expected a whole number from 1 to 4096 after 'width', found '4097'");
  expect_parse_error("type afada\nheight 2\nwidth 2.5\nmap\n", 3, "after 'width', found '2.5'");
}

TEST(GridMapErrors, MissingWidthOrHeight) {
  expect_parse_error("type octile\nheight 2\nmap\n..\n..\n", 3, "missing 'width N' before 'map'");
  expect_parse_error("type afada\nwidth 2\nmap\n..\n..\n", 3, "missing 'height N' before 'map'");
}

TEST(GridMapErrors, UnknownHeaderLine) {
  expect_parse_error("type octile\nheight 2\nwidth 2\nmapp\n..\n..\n", 4,
                     "expected 'height N', 'width N' or 'map', found 'mapp'");
  expect_parse_error("type octile\nheight 2 3\n", 2, "expected 'height N', 'width N' or 'map'");
}

TEST(GridMapErrors, HeaderEndsEarly) {
  expect_parse_error("type octile\nheight 2\nwidth 2\n", 4,
                     "unexpected end of file, expected 'height N', 'width N' or 'map'");
}

TEST(GridMapErrors, GridRowTooShortOrTooLong) {
  expect_parse_error("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", 6,
                     "grid row 2 has 2 characters, expected width 3");
  expect_parse_error("type octile\nheight 2\nwidth 3\nmap\n....\n...\n", 5,
                     "grid row 1 has 4 characters, expected width 3");
  expect_parse_error("type afada\nheight 2\nwidth 3\nmap\n...\n\n", 6, "grid row 2 has 0 characters, expected width 3");
}

TEST(GridMapErrors, GridRowWidthFromFixture) {
  const std::string path = AFADA_TEST_DATA_DIR "/bad-row-width.map";
  const Failure f = failure_of([&] { (void)GridMap::read(path); });
  ASSERT_TRUE(f.thrown);
  EXPECT_EQ(f.source, path);
  EXPECT_EQ(f.line, 6);
  EXPECT_NE(f.what.find(path + ":6: "), std::string::npos) << f.what;
  EXPECT_NE(f.what.find("grid row 2 has 3 characters, expected width 4"), std::string::npos) << f.what;
}

TEST(GridMapErrors, UnknownGridCharacter) {
  expect_parse_error("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", 6,
                     "column 2: unknown cell character 'x', expected one of . G S @ O T W");
  expect_parse_error("type afada\nheight 1\nwidth 3\nmap\n..#\n", 5,
                     "column 3: unknown cell character '#', expected one of . G S @ O T W ^ > v < P");
}

TEST(GridMapErrors, AfadaCharactersRejectedInMovingAiFile) {
  const std::string afada_only = "^>v<P";
  for (char c : afada_only) {
    expect_parse_error(std::string("type octile\nheight 1\nwidth 3\nmap\n.") + c + ".\n", 5,
                       std::string("column 2: unknown cell character '") + c + "', expected one of . G S @ O T W");
  }
}

TEST(GridMapErrors, FewerGridRowsThanHeight) {
  expect_parse_error("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", 7,
                     "unexpected end of file, expected grid row 3 of 3");
  expect_parse_error("type afada\nheight 2\nwidth 2\nmap\n", 5, "unexpected end of file, expected grid row 1 of 2");
  // Without a final newline the missing row is still the line after the last one.
  expect_parse_error("type octile\nheight 3\nwidth 2\nmap\n..\n..", 7, "expected grid row 3 of 3");
}

TEST(GridMapErrors, TextAfterMovingAiGrid) {
  expect_parse_error("type octile\nheight 1\nwidth 2\nmap\n..\n\nentry 0 0\n", 7,
                     "unexpected text after the 1 grid rows: 'entry 0 0'");
  expect_parse_error("type octile\nheight 2\nwidth 2\nmap\n..\n..\n..\n", 7, "unexpected text after the 2 grid rows");
  expect_parse_error("type octile\nheight 1\nwidth 2\nmap\n..\n# comment\n", 6,
                     "unexpected text after the 1 grid rows");
}

TEST(GridMapErrors, UnknownDirective) {
  expect_parse_error(afada_map({"..", ".."}, "entry 0 0\nteleport 1 1\n"), 8,
                     "unknown directive 'teleport', expected name, entry, exit, exits, may-fail or #");
  expect_parse_error(afada_map({".."}, "\n\nEntry 0 0\n"), 8, "unknown directive 'Entry'");
}

TEST(GridMapErrors, DirectiveWithWrongArgumentCount) {
  expect_parse_error(afada_map({"..", ".."}, "entry 1\n"), 7, "expected 'entry X Y'");
  expect_parse_error(afada_map({"..", ".."}, "exit 1 1 1\n"), 7, "expected 'exit X Y'");
  expect_parse_error(afada_map({"..", ".."}, "may-fail\n"), 7, "expected 'may-fail X Y'");
  expect_parse_error(afada_map({"..", ".."}, "name gate 1\n"), 7, "expected 'name NAME X Y'");
  expect_parse_error(afada_map({"..", ".."}, "name gate 1 1 1\n"), 7, "expected 'name NAME X Y'");
  expect_parse_error(afada_map({"..", ".."}, "exits 1 1\n"), 7, "expected 'exits X Y DIRS");
  expect_parse_error(afada_map({"..", ".."}, "# ok\nexits 1 1 N S\n"), 8, "expected 'exits X Y DIRS");
}

TEST(GridMapErrors, CoordinatesNotNumbers) {
  expect_parse_error(afada_map({"..", ".."}, "entry a 1\n"), 7,
                     "'entry' expects the cell's column and row as two whole numbers");
  expect_parse_error(afada_map({"..", ".."}, "name gate 1 1x\n"), 7,
                     "'name' expects the cell's column and row as two whole numbers");
}

TEST(GridMapErrors, CoordinatesOutsideTheGrid) {
  // 3 wide, 2 high: x ranges over 0..2, y over 0..1.
  expect_parse_error(afada_map({"...", "..."}, "exit 3 0\n"), 7, "(3,0) is outside the 3x2 grid");
  expect_parse_error(afada_map({"...", "..."}, "entry 0 2\n"), 7, "(0,2) is outside the 3x2 grid");
  expect_parse_error(afada_map({"...", "..."}, "may-fail -1 0\n"), 7, "(-1,0) is outside the 3x2 grid");
  expect_parse_error(afada_map({"...", "..."}, "name n 2 -1\n"), 7, "(2,-1) is outside the 3x2 grid");
  expect_parse_error(afada_map({"...", "..."}, "exits 9 9 N\n"), 7, "(9,9) is outside the 3x2 grid");
}

TEST(GridMapErrors, DirectiveOnBlockedCell) {
  expect_parse_error(afada_map({".@.", "..."}, "entry 1 0\n"), 7, "(1,0) is not a cell (blocked)");
  expect_parse_error(afada_map({"...", "T.."}, "\nname x 0 1\n"), 8, "(0,1) is not a cell (blocked)");
  expect_parse_error(afada_map({"...", "..W"}, "exits 2 1 N\n"), 7, "(2,1) is not a cell (blocked)");
}

TEST(GridMapErrors, DirectiveOnBlockedCellFromFixture) {
  const std::string path = AFADA_TEST_DATA_DIR "/bad-directive.map";
  const Failure f = failure_of([&] { (void)GridMap::read(path); });
  ASSERT_TRUE(f.thrown);
  EXPECT_EQ(f.line, 9);
  EXPECT_EQ(f.what, path + ":9: (1,1) is not a cell (blocked)");
}

TEST(GridMapErrors, DuplicateName) {
  expect_parse_error(afada_map({"...", "..."}, "name gate 0 0\nentry 1 1\nname gate 2 1\n"), 9,
                     "the name 'gate' is used twice");
}

TEST(GridMapErrors, InvalidName) {
  expect_parse_error(afada_map({".."}, "name 9lives 0 0\n"), 6, "'9lives' is not a valid name");
  expect_parse_error(afada_map({".."}, "name a.b 0 0\n"), 6, "'a.b' is not a valid name");
}

TEST(GridMapErrors, InvalidDirectionLetter) {
  expect_parse_error(afada_map({"..", ".."}, "exits 0 0 NX\n"), 7,
                     "'X' is not a direction, expected letters from NESW");
  expect_parse_error(afada_map({"..", ".."}, "exits 0 0 n\n"), 7, "'n' is not a direction, expected letters from NESW");
  expect_parse_error(afada_map({"..", ".."}, "exits 0 0 -N\n"), 7, "'-' is not a direction");
}

TEST(GridMapErrors, LineNumbersCountCrLfLinesOnce) {
  expect_parse_error("type afada\r\nheight 1\r\nwidth 2\r\nmap\r\n..\r\n\r\nbogus\r\n", 7, "unknown directive 'bogus'");
  expect_parse_error("type octile\r\nheight 1\r\nwidth 2\r\nmap\r\n.\r\n", 5,
                     "grid row 1 has 1 characters, expected width 2");
}

TEST(GridMapErrors, SourceNameIsWhatTheCallerPassed) {
  expect_parse_error("type octile\nheight 1\nwidth 2\nmap\n.q\n", 5, "unknown cell character 'q'",
                     "scenarios/floor-3.map");
}

TEST(GridMapErrors, NonexistentFile) {
  const std::string path = AFADA_TEST_DATA_DIR "/no-such-map.map";
  const Failure f = failure_of([&] { (void)GridMap::read(path); });
  ASSERT_TRUE(f.thrown);
  EXPECT_EQ(f.source, path);
  EXPECT_EQ(f.line, 0);
  EXPECT_NE(f.what.find(path), std::string::npos) << f.what;
  EXPECT_NE(f.what.find("cannot open the map file"), std::string::npos) << f.what;
  EXPECT_THROW((void)GridMap::read(path), InputError);
}

// What cannot be a map file is refused before it is read: a folder (which used to
// read as an empty file, "unexpected end of file"), a device or a pipe (/dev/zero
// was read until memory ran out), and a file above the size limit.
TEST(GridMapErrors, NotARegularFileOrTooLarge) {
  const Failure folder = failure_of([] { (void)GridMap::read(AFADA_TEST_DATA_DIR); });
  ASSERT_TRUE(folder.thrown);
  EXPECT_NE(folder.what.find("is a folder, expected a map file"), std::string::npos) << folder.what;
  const Failure device = failure_of([] { (void)GridMap::read("/dev/zero"); });
  ASSERT_TRUE(device.thrown);
  EXPECT_NE(device.what.find("/dev/zero: not a regular file"), std::string::npos) << device.what;
  // A sparse file one byte over the limit: nothing of it is read.
  const std::filesystem::path big =
      std::filesystem::temp_directory_path() / ("afada-big-" + std::to_string(::getpid()) + ".map");
  { std::ofstream(big) << "type octile\n"; }
  std::filesystem::resize_file(big, (64U << 20U) + 1U);  // the documented 64 MiB
  const Failure huge = failure_of([&] { (void)GridMap::read(big); });
  std::filesystem::remove(big);
  ASSERT_TRUE(huge.thrown);
  EXPECT_NE(huge.what.find("larger than the limit of 64 MiB"), std::string::npos) << huge.what;
}

}  // namespace
}  // namespace afada
