#include "core/output_files.hpp"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>
#include <system_error>

#include "core/input_error.hpp"

namespace afada {

void OutputFiles::check_writable_folder(const std::filesystem::path& path, const std::string& option) {
  const auto folder = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    throw InputError("command line", 0,
                     fmt::format("{} {}: the folder '{}' does not exist", option, path.string(), folder.string()));
  }
}

void OutputFiles::add(std::filesystem::path path, std::string content) {
  files_.emplace_back(std::move(path), std::move(content));
}

void OutputFiles::commit() {
  std::vector<std::filesystem::path> temps;
  auto cleanup = [&] {
    std::error_code ec;
    for (const auto& t : temps) std::filesystem::remove(t, ec);
  };
  for (const auto& [path, content] : files_) {
    auto temp = path;
    temp += ".partial";
    temps.push_back(temp);
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) {
      cleanup();
      throw std::runtime_error(fmt::format("{}: cannot write the file", path.string()));
    }
  }
  for (std::size_t i = 0; i < files_.size(); ++i) {
    std::error_code ec;
    std::filesystem::rename(temps[i], files_[i].first, ec);
    if (ec) {
      cleanup();
      throw std::runtime_error(fmt::format("{}: cannot write the file ({})", files_[i].first.string(), ec.message()));
    }
  }
  files_.clear();
}

}  // namespace afada
