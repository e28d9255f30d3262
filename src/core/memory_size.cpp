#include "core/memory_size.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <charconv>
#include <cmath>

namespace afada {

std::uint64_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
}

std::optional<std::uint64_t> parse_memory_size(std::string_view text) {
  double scale = 1.0;
  if (!text.empty()) {
    constexpr std::string_view kUnits = "KMGT";
    if (const auto u = kUnits.find(text.back()); u != std::string_view::npos) {
      scale = std::pow(1000.0, static_cast<double>(u + 1));
      text.remove_suffix(1);
    }
  }
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || text.front() == '-' || text.front() == '+' || ec != std::errc() || ptr != end) {
    return std::nullopt;
  }
  const double bytes = std::floor(v * scale);
  if (!std::isfinite(bytes) || bytes < 1.0 || bytes > 1.8e19) return std::nullopt;
  return static_cast<std::uint64_t>(bytes);
}

std::string memory_text(double bytes) {
  constexpr std::array<const char*, 7> kUnits{"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  std::size_t u = 0;
  while (bytes >= 1000.0 && u + 1 < kUnits.size()) {
    bytes /= 1000.0;
    ++u;
  }
  return u == 0 ? fmt::format("{:.0f} bytes", bytes) : fmt::format("{:.1f} {}", bytes, kUnits[u]);
}

std::string MemoryLimit::describe() const {
  if (given) return memory_text(static_cast<double>(bytes)) + " (--max-memory)";
  return memory_text(static_cast<double>(bytes)) + " (this machine's memory; --max-memory sets another)";
}

}  // namespace afada
