// The floor plan: which grid slots hold a cell and how each cell is configured
// (one-way exits, parking bay, entry/exit, name, may fail). Read from movingai
// `.map` files unchanged, or from the afada map format (docs/map-format.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/ids.hpp"

namespace afada {

enum class CellKind : std::uint8_t {
  Blocked,  // no cell here (movingai '@', 'O', 'T', 'W')
  Open,     // an ordinary cell; its exits say where a vehicle may go from it
  Bay,      // a parking bay: a side pocket of the aisle, never a through route
};

struct CellSpec {
  CellKind kind = CellKind::Blocked;
  DirectionSet exits;     // directions a vehicle may leave this cell in
  bool may_fail = false;  // the scenario may make this cell fail at run time
  bool entry = false;     // vehicles may enter the system here
  bool exit = false;      // vehicles may leave the system here
};

class GridMap {
 public:
  enum class Format { MovingAi, Afada };

  // Reads either format (chosen by the `type` line). Throws InputError naming the
  // file, the line and what was expected.
  static GridMap read(const std::filesystem::path& file);
  static GridMap parse(const std::string& text, const std::string& source_name);

  // An all-open map; handy for tests and benchmarks.
  static GridMap open_grid(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t slot_count() const { return cells_.size(); }
  const std::string& name() const { return name_; }
  Format format() const { return format_; }

  bool inside(Position p) const { return p.x >= 0 && p.y >= 0 && p.x < width_ && p.y < height_; }
  CellId id_of(Position p) const { return CellId{static_cast<std::uint32_t>(p.y * width_ + p.x)}; }
  Position position_of(CellId id) const {
    return {static_cast<int>(id.value % static_cast<std::uint32_t>(width_)),
            static_cast<int>(id.value / static_cast<std::uint32_t>(width_))};
  }
  const CellSpec& at(Position p) const { return cells_[id_of(p).value]; }
  bool has_cell(Position p) const { return inside(p) && at(p).kind != CellKind::Blocked; }
  std::size_t cell_count() const;

  // Whether a vehicle may move from the cell at `from` to its neighbour in
  // direction `d`, both cells being present. The rule, in one place:
  //  - a bay can be entered from any adjacent non-bay cell, whatever that cell's
  //    one-way direction, and is left towards the non-bay neighbours its exits allow;
  //  - bays never lead into bays;
  //  - otherwise the move must be one of `from`'s exits.
  bool can_move(Position from, Direction d) const;
  // The same rule for two given cell specs (`to` lies in direction `d` of `from`).
  static bool move_allowed(const CellSpec& from, const CellSpec& to, Direction d);

  // The spec a cell gets when it is added at run time at `p`: the map's own if the
  // map has a cell there, else an ordinary two-way cell.
  CellSpec spec_for_added_cell(Position p) const;

  const std::map<std::string, Position>& names() const { return names_; }
  std::optional<Position> named(const std::string& name) const;

  // Writes the afada format; read(write(m)) == m.
  std::string to_afada_text() const;

 private:
  friend class MapParser;
  int width_ = 0;
  int height_ = 0;
  std::string name_;
  Format format_ = Format::MovingAi;
  std::vector<CellSpec> cells_;  // indexed by CellId
  std::map<std::string, Position> names_;
};

}  // namespace afada
