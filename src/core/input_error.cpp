#include "core/input_error.hpp"

#include <fmt/format.h>

#include <fstream>
#include <system_error>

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
  const auto fail = [&](const std::string& why) { throw InputError(file.string(), 0, why); };
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(file, ec);
  if (std::filesystem::is_directory(st)) fail(fmt::format("is a folder, expected a {} file", what));
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
    fail(fmt::format("not a regular file (a device, a pipe or a socket), expected a {} file", what));
  }
  std::ifstream in(file, std::ios::binary);
  if (ec || !in) fail(fmt::format("cannot open the {} file", what));
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (!ec && size > kMaxInputFileBytes) {
    fail(fmt::format("{} bytes, larger than the limit of {} MiB for a {} file", size, kMaxInputFileBytes >> 20U, what));
  }
  // Read no more than the limit even if the file grows meanwhile.
  std::string text(static_cast<std::size_t>(ec ? 0 : size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  char extra[4096];
  while (in.read(extra, sizeof extra) || in.gcount() > 0) {
    text.append(extra, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxInputFileBytes) {
      fail(fmt::format("larger than the limit of {} MiB for a {} file", kMaxInputFileBytes >> 20U, what));
    }
  }
  return text;
}

}  // namespace afada
