#include "core/input_error.hpp"

#include <fmt/format.h>

namespace afada {

namespace {
std::string format_message(const std::string& source, int line, const std::string& message) {
  if (line > 0) return fmt::format("{}:{}: {}", source, line, message);
  return fmt::format("{}: {}", source, message);
}
}  // namespace

InputError::InputError(std::string source, int line, const std::string& message)
    : std::runtime_error(format_message(source, line, message)), source_(std::move(source)), line_(line) {}

}  // namespace afada
