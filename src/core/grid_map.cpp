#include "core/grid_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <sstream>

#include "core/input_error.hpp"

namespace afada {

namespace {

struct Line {
  int number = 0;  // 1-based
  std::string text;
};

std::vector<Line> split_lines(const std::string& text) {
  std::vector<Line> lines;
  std::istringstream in(text);
  std::string s;
  int n = 0;
  while (std::getline(in, s)) {
    if (!s.empty() && s.back() == '\r') s.pop_back();
    lines.push_back({++n, s});
  }
  return lines;
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

bool parse_int(const std::string& s, int& out) {
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && ptr == end;
}

bool is_blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c) != 0; });
}

// Reads one grid character into a CellSpec; false if the format does not know it.
bool spec_from_char(char c, GridMap::Format format, CellSpec& spec) {
  switch (c) {
    case '.':
    case 'G':
    case 'S': spec = {CellKind::Open, DirectionSet::all()}; return true;
    case '@':
    case 'O':
    case 'T':
    case 'W': spec = {}; return true;
    default: break;
  }
  if (format != GridMap::Format::Afada) return false;
  switch (c) {
    case '^': spec = {CellKind::Open, DirectionSet::only(Direction::North)}; return true;
    case '>': spec = {CellKind::Open, DirectionSet::only(Direction::East)}; return true;
    case 'v': spec = {CellKind::Open, DirectionSet::only(Direction::South)}; return true;
    case '<': spec = {CellKind::Open, DirectionSet::only(Direction::West)}; return true;
    case 'P': spec = {CellKind::Bay, DirectionSet::all()}; return true;
    default: return false;
  }
}

char char_from_spec(const CellSpec& s) {
  if (s.kind == CellKind::Blocked) return '@';
  if (s.kind == CellKind::Bay) return 'P';
  if (s.exits == DirectionSet::all()) return '.';
  for (Direction d : kDirections) {
    if (s.exits == DirectionSet::only(d)) return "^>v<"[index(d)];
  }
  return '.';  // other exit sets are written as `exits` directives
}

bool valid_name(const std::string& n) {
  if (n.empty() || !(std::isalpha(static_cast<unsigned char>(n[0])) || n[0] == '_')) return false;
  return std::all_of(n.begin(), n.end(), [](unsigned char c) { return std::isalnum(c) != 0 || c == '_' || c == '-'; });
}

}  // namespace

class MapParser {
 public:
  MapParser(const std::string& text, std::string source) : lines_(split_lines(text)), source_(std::move(source)) {}

  GridMap parse() {
    GridMap m;
    m.name_ = std::filesystem::path(source_).stem().string();
    read_header(m);
    read_grid(m);
    read_directives(m);
    return m;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const { throw InputError(source_, line, what); }

  const Line& next_line(const char* expected) {
    if (pos_ >= lines_.size()) {
      fail(lines_.empty() ? 1 : lines_.back().number + 1, fmt::format("unexpected end of file, expected {}", expected));
    }
    return lines_[pos_++];
  }

  void read_header(GridMap& m) {
    const Line& type_line = next_line("'type octile' or 'type afada'");
    auto w = words(type_line.text);
    if (w.size() != 2 || w[0] != "type") {
      fail(type_line.number, fmt::format("expected 'type octile' or 'type afada', found '{}'", type_line.text));
    }
    if (w[1] == "octile") {
      m.format_ = GridMap::Format::MovingAi;
    } else if (w[1] == "afada") {
      m.format_ = GridMap::Format::Afada;
    } else {
      fail(type_line.number, fmt::format("unknown map type '{}', expected 'octile' (movingai) or 'afada'", w[1]));
    }
    bool have_h = false;
    bool have_w = false;
    while (true) {
      const Line& l = next_line("'height N', 'width N' or 'map'");
      w = words(l.text);
      if (w.size() == 1 && w[0] == "map") break;
      if (w.size() == 2 && (w[0] == "height" || w[0] == "width")) {
        int v = 0;
        if (!parse_int(w[1], v) || v <= 0 || v > 4096) {
          fail(l.number, fmt::format("expected a whole number from 1 to 4096 after '{}', found '{}'", w[0], w[1]));
        }
        (w[0] == "height" ? m.height_ : m.width_) = v;
        (w[0] == "height" ? have_h : have_w) = true;
        continue;
      }
      fail(l.number, fmt::format("expected 'height N', 'width N' or 'map', found '{}'", l.text));
    }
    if (!have_h || !have_w) {
      fail(lines_[pos_ - 1].number, have_h ? "missing 'width N' before 'map'" : "missing 'height N' before 'map'");
    }
  }

  void read_grid(GridMap& m) {
    m.cells_.assign(static_cast<std::size_t>(m.width_) * static_cast<std::size_t>(m.height_), {});
    const char* legend =
        m.format_ == GridMap::Format::Afada ? "one of . G S @ O T W ^ > v < P" : "one of . G S @ O T W";
    for (int y = 0; y < m.height_; ++y) {
      const Line& l = next_line(fmt::format("grid row {} of {}", y + 1, m.height_).c_str());
      if (static_cast<int>(l.text.size()) != m.width_) {
        fail(l.number, fmt::format("grid row {} has {} characters, expected width {}", y + 1, l.text.size(), m.width_));
      }
      for (int x = 0; x < m.width_; ++x) {
        CellSpec spec;
        if (!spec_from_char(l.text[static_cast<std::size_t>(x)], m.format_, spec)) {
          fail(l.number, fmt::format("column {}: unknown cell character '{}', expected {}", x + 1,
                                     l.text[static_cast<std::size_t>(x)], legend));
        }
        m.cells_[m.id_of({x, y}).value] = spec;
      }
    }
  }

  Position read_position(const Line& l, const std::vector<std::string>& w, std::size_t at, const GridMap& m) {
    int x = 0;
    int y = 0;
    if (w.size() < at + 2 || !parse_int(w[at], x) || !parse_int(w[at + 1], y)) {
      fail(l.number, fmt::format("'{}' expects the cell's column and row as two whole numbers", w[0]));
    }
    const Position p{x, y};
    if (!m.inside(p)) {
      fail(l.number, fmt::format("{} is outside the {}x{} grid", to_string(p), m.width_, m.height_));
    }
    if (m.at(p).kind == CellKind::Blocked) fail(l.number, fmt::format("{} is not a cell (blocked)", to_string(p)));
    return p;
  }

  void read_directives(GridMap& m) {
    for (; pos_ < lines_.size(); ++pos_) {
      const Line& l = lines_[pos_];
      if (is_blank(l.text)) continue;
      if (m.format_ == GridMap::Format::MovingAi) {
        fail(l.number, fmt::format("unexpected text after the {} grid rows: '{}'", m.height_, l.text));
      }
      auto w = words(l.text);
      if (w[0][0] == '#') continue;
      read_directive(m, l, w);
    }
  }

  void read_directive(GridMap& m, const Line& l, const std::vector<std::string>& w) {
    const std::string& d = w[0];
    auto expect_words = [&](std::size_t n, const char* usage) {
      if (w.size() != n) fail(l.number, fmt::format("expected '{}'", usage));
    };
    if (d == "name") {
      expect_words(4, "name NAME X Y");
      if (!valid_name(w[1])) fail(l.number, fmt::format("'{}' is not a valid name (letters, digits, _ and -)", w[1]));
      const Position p = read_position(l, w, 2, m);
      if (!m.names_.emplace(w[1], p).second) fail(l.number, fmt::format("the name '{}' is used twice", w[1]));
    } else if (d == "entry" || d == "exit" || d == "may-fail") {
      expect_words(3, fmt::format("{} X Y", d).c_str());
      CellSpec& s = m.cells_[m.id_of(read_position(l, w, 1, m)).value];
      (d == "entry" ? s.entry : d == "exit" ? s.exit : s.may_fail) = true;
    } else if (d == "exits") {
      expect_words(4, "exits X Y DIRS (letters from NESW, or - for none)");
      CellSpec& s = m.cells_[m.id_of(read_position(l, w, 1, m)).value];
      DirectionSet set;
      if (w[3] != "-") {
        for (char c : w[3]) {
          auto dir = direction_from_letter(c);
          if (!dir) fail(l.number, fmt::format("'{}' is not a direction, expected letters from NESW", c));
          set.insert(*dir);
        }
      }
      s.exits = set;
    } else {
      fail(l.number, fmt::format("unknown directive '{}', expected name, entry, exit, exits, may-fail or #", d));
    }
  }

  std::vector<Line> lines_;
  std::string source_;
  std::size_t pos_ = 0;
};

GridMap GridMap::read(const std::filesystem::path& file) { return parse(read_input_file(file, "map"), file.string()); }

GridMap GridMap::parse(const std::string& text, const std::string& source_name) {
  return MapParser(text, source_name).parse();
}

GridMap GridMap::open_grid(int width, int height) {
  GridMap m;
  m.width_ = width;
  m.height_ = height;
  m.name_ = fmt::format("open-{}x{}", width, height);
  m.cells_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                  CellSpec{CellKind::Open, DirectionSet::all()});
  return m;
}

std::size_t GridMap::cell_count() const {
  return static_cast<std::size_t>(
      std::count_if(cells_.begin(), cells_.end(), [](const CellSpec& s) { return s.kind != CellKind::Blocked; }));
}

bool GridMap::can_move(Position from, Direction d) const {
  const Position to = step(from, d);
  if (!has_cell(from) || !has_cell(to)) return false;
  return move_allowed(at(from), at(to), d);
}

bool GridMap::move_allowed(const CellSpec& a, const CellSpec& b, Direction d) {
  if (a.kind == CellKind::Blocked || b.kind == CellKind::Blocked) return false;
  if (a.kind == CellKind::Bay) return b.kind != CellKind::Bay && a.exits.contains(d);
  if (b.kind == CellKind::Bay) return true;
  return a.exits.contains(d);
}

CellSpec GridMap::spec_for_added_cell(Position p) const {
  if (has_cell(p)) return at(p);
  return CellSpec{CellKind::Open, DirectionSet::all()};
}

std::optional<Position> GridMap::named(const std::string& name) const {
  auto it = names_.find(name);
  if (it == names_.end()) return std::nullopt;
  return it->second;
}

std::string GridMap::to_afada_text() const {
  std::string out = fmt::format("type afada\nheight {}\nwidth {}\nmap\n", height_, width_);
  std::string directives;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const CellSpec& s = at({x, y});
      const char c = char_from_spec(s);
      out += c;
      if (s.kind == CellKind::Blocked) continue;
      CellSpec implied;
      spec_from_char(c, Format::Afada, implied);
      if (implied.exits != s.exits) directives += fmt::format("exits {} {} {}\n", x, y, s.exits.letters());
      if (s.entry) directives += fmt::format("entry {} {}\n", x, y);
      if (s.exit) directives += fmt::format("exit {} {}\n", x, y);
      if (s.may_fail) directives += fmt::format("may-fail {} {}\n", x, y);
    }
    out += '\n';
  }
  for (const auto& [n, p] : names_) directives += fmt::format("name {} {} {}\n", n, p.x, p.y);
  return out + directives;
}

}  // namespace afada
