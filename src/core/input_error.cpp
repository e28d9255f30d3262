#include "core/input_error.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

namespace afada {

namespace {
std::string format_message(const std::string& source, int line, const std::string& message) {
  if (line > 0) return fmt::format("{}:{}: {}", source, line, message);
  return fmt::format("{}: {}", source, message);
}
}  // namespace

InputError::InputError(std::string source, int line, const std::string& message)
    : std::runtime_error(format_message(source, line, message)), source_(std::move(source)), line_(line) {}

std::string read_input_file(const std::filesystem::path& file, const char* what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), 0, fmt::format("cannot open the {} file", what));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace afada
