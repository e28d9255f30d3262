// Reading XML element by element (SUMO's route files and outputs) with expat: the
// one XML reader of the tree. Writing XML is plain text (core/xml_text.hpp).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace afada {

// One opening tag: its name, its attributes and its 1-based line.
class XmlElement {
 public:
  XmlElement(std::string_view tag, const char** attributes, int line)
      : tag_(tag), attributes_(attributes), line_(line) {}
  std::string_view tag() const { return tag_; }
  int line() const { return line_; }
  std::optional<std::string_view> get(std::string_view name) const;

 private:
  std::string_view tag_;
  const char** attributes_;  // name, value, name, value, ..., nullptr (expat's layout)
  int line_;
};

// Reads `xml` with expat, calling `open` for every opening tag and `close` (if
// given) with the name of every closing one. Throws InputError(source, line, ...)
// for XML that is not well-formed; exceptions from the callbacks pass through.
void read_xml(const std::string& xml, const std::string& source, const std::function<void(const XmlElement&)>& open,
              const std::function<void(std::string_view)>& close = {});

}  // namespace afada
