// The progress line long runs print on a terminal (stderr, only if it is one).
#pragma once

#include <fmt/format.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <string>

namespace afada {

class ProgressLine {
 public:
  explicit ProgressLine(bool quiet) : show_(!quiet && isatty(STDERR_FILENO) != 0) {}
  ~ProgressLine() {
    if (show_) std::fprintf(stderr, "\r%60s\r", "");  // leaves the terminal as it was
  }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void operator()(double now_s, double limit_s) const {
    if (show_) line(fmt::format("simulated {:.0f} s of at most {:.0f} s", now_s, limit_s));
  }
  // What is being done until the next line replaces it.
  void note(const std::string& what) const {
    if (show_) line(what);
  }
  // A step before the run: "the map's diameter: BFS from 1200 of 40000 cells".
  void step(const char* what, std::size_t done, std::size_t total, const char* unit) const {
    if (show_) line(fmt::format("{} {} of {} {}", what, done, total, unit));
  }

 private:
  // Padded to the width the destructor clears: a shorter line leaves nothing of a
  // longer one before it.
  static void line(const std::string& text) { std::fprintf(stderr, "\r  %-58.58s", text.c_str()); }
  bool show_;
};

}  // namespace afada
