// The one error type for bad user input (maps, scenarios, options): it names the
// source, the line where there is one, and what was expected.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace afada {

class InputError : public std::runtime_error {
 public:
  // `line` is 1-based; 0 when the problem has no line (e.g. a command-line option).
  InputError(std::string source, int line, const std::string& message);

  const std::string& source() const { return source_; }
  int line() const { return line_; }

 private:
  std::string source_;
  int line_;
};

// The largest input file read (maps, scenarios, .scen and route files): 64 MiB, far
// above the largest map (4096 x 4096 cells, 17 MB of text).
inline constexpr std::uintmax_t kMaxInputFileBytes = 64U << 20U;

// The whole content of a text file the user named. InputError before anything is
// read if it is not a regular file (a folder, a device such as /dev/zero, a pipe) or
// is larger than kMaxInputFileBytes, and "cannot open the <what> file" if it cannot
// be read.
std::string read_input_file(const std::filesystem::path& file, const char* what);

}  // namespace afada
