#include "sumo_files/sumo_network.hpp"

#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "core/input_error.hpp"
#include "sumo_files/programs.hpp"

namespace afada::sumo {

std::string junction_id(Position p) { return fmt::format("c{}_{}", p.x, p.y); }

std::string edge_id(Position from, Position to) { return junction_id(from) + "-" + junction_id(to); }

namespace {
// A whole number of 0 or more as fmt writes it (no sign, no leading zero) at the
// front of `text`, which is removed from it.
std::optional<int> take_number(std::string_view& text) {
  int n = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, n);
  const std::size_t used = static_cast<std::size_t>(ptr - text.data());
  if (ec != std::errc() || text[0] == '-' || (text[0] == '0' && used > 1)) return std::nullopt;
  text.remove_prefix(used);
  return n;
}

bool take(std::string_view& text, char c) {
  if (text.empty() || text[0] != c) return false;
  text.remove_prefix(1);
  return true;
}

std::optional<Position> take_junction(std::string_view& text) {
  if (!take(text, 'c')) return std::nullopt;
  const std::optional<int> x = take_number(text);
  if (!x || !take(text, '_')) return std::nullopt;
  const std::optional<int> y = take_number(text);
  if (!y) return std::nullopt;
  return Position{*x, *y};
}
}  // namespace

std::optional<std::pair<Position, Position>> parse_edge_id(std::string_view id) {
  const std::optional<Position> from = take_junction(id);
  if (!from || !take(id, '-')) return std::nullopt;
  const std::optional<Position> to = take_junction(id);
  if (!to || !id.empty()) return std::nullopt;
  return std::pair{*from, *to};
}

bool NetworkCells::can_move(Position p, Direction d) const {
  const Position q = step(p, d);
  if (!has(p) || !has(q)) return false;
  return GridMap::move_allowed(map_.spec_for_added_cell(p), map_.spec_for_added_cell(q), d);
}

void check_network_cells(const NetworkCells& cells, const std::string& source) {
  const GridMap& map = cells.map();
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      for (Direction d : kDirections) {
        if (cells.can_move({x, y}, d)) return;
      }
    }
  }
  throw InputError(source, 0,
                   "no move between two cells (one cell alone, cells apart, or bays only): a SUMO network needs at "
                   "least one edge");
}

std::string nodes_xml(const NetworkCells& cells, const NetworkOptions& o) {
  const GridMap& map = cells.map();
  std::string out = fmt::format("<!-- afada: the cells of {} as junctions, {} m apart -->\n<nodes>\n",
                                map.name().empty() ? "a map" : map.name(), o.cell_size_m);
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const Position p{x, y};
      if (!cells.has(p)) continue;
      out += fmt::format(R"(  <node id="{}" x="{:.3f}" y="{:.3f}" type="unregulated"/>)", junction_id(p),
                         x * o.cell_size_m, (map.height() - 1 - y) * o.cell_size_m);
      out += '\n';
    }
  }
  out += "</nodes>\n";
  return out;
}

std::string edges_xml(const NetworkCells& cells, const NetworkOptions& o) {
  const GridMap& map = cells.map();
  std::string out = "<!-- afada: one edge per allowed move between neighbouring cells -->\n<edges>\n";
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const Position p{x, y};
      if (!cells.has(p)) continue;
      for (Direction d : kDirections) {
        const Position q = step(p, d);
        if (!cells.can_move(p, d)) continue;
        out += fmt::format(R"(  <edge id="{}" from="{}" to="{}" numLanes="1" width="{:.2f}" speed="{:.2f}"/>)",
                           edge_id(p, q), junction_id(p), junction_id(q), o.lane_width_m, o.speed_mps);
        out += '\n';
      }
    }
  }
  out += "</edges>\n";
  return out;
}

std::vector<std::string> netconvert_args(const NetworkFiles& f) {
  return {"netconvert",
          "-n",
          f.nodes.filename().string(),
          "-e",
          f.edges.filename().string(),
          "-o",
          f.net.filename().string(),
          "--offset.disable-normalization",
          "--default.junctions.radius",
          "0",
          "--no-internal-links",
          "--no-turnarounds.geometry",
          "false"};
}

std::string netconvert_command(const NetworkFiles& f) {
  std::string text;
  for (const std::string& a : netconvert_args(f)) text += (text.empty() ? "" : " ") + a;
  return text;
}

void run_netconvert(const NetworkFiles& f, const std::filesystem::path& dir) {
  const ChildResult r = run_checked(sumo_program(netconvert_args(f), dir), kToolTimeLimit);
  if (r.out.find("Warning") != std::string::npos || r.out.find("Error") != std::string::npos) {
    throw std::runtime_error("netconvert warned:\n" + r.out);
  }
}

namespace {

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error(fmt::format("cannot write {}", p.string()));
}

}  // namespace

NetworkFiles write_network(const NetworkCells& cells, const NetworkOptions& o, const std::filesystem::path& dir,
                           const std::string& stem) {
  if (!(o.cell_size_m > 0.0)) throw std::invalid_argument("cell size must be positive");
  check_network_cells(cells, cells.map().name());
  const NetworkFiles f{dir / (stem + ".nod.xml"), dir / (stem + ".edg.xml"), dir / (stem + ".net.xml")};
  // Built in a folder of its own with the final names (netconvert records them in
  // the net), then moved into place: nothing of a failed build is left behind.
  std::filesystem::create_directories(dir);
  const ScratchDir work(dir, ".afada-net-" + stem + "-");
  const NetworkFiles tmp{work.path() / f.nodes.filename(), work.path() / f.edges.filename(),
                         work.path() / f.net.filename()};
  write_text(tmp.nodes, nodes_xml(cells, o));
  write_text(tmp.edges, edges_xml(cells, o));
  run_netconvert(tmp, work.path());
  // netconvert stamps the build time into its header comment; drop it so one map
  // gives one file.
  std::ostringstream text;
  text << std::ifstream(tmp.net, std::ios::binary).rdbuf();
  std::string net = text.str();
  const std::string mark = "<!-- generated on ";
  const auto at = net.find(mark);
  const auto by = at == std::string::npos ? std::string::npos : net.find(" by ", at);
  if (by != std::string::npos) net.replace(at, by - at, "<!-- generated");
  write_text(tmp.net, net);
  for (const auto& [from, to] : {std::pair{tmp.nodes, f.nodes}, {tmp.edges, f.edges}, {tmp.net, f.net}}) {
    std::filesystem::rename(from, to);
  }
  return f;
}

}  // namespace afada::sumo
