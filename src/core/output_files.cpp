#include "core/output_files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "core/input_error.hpp"

namespace afada {

namespace {

// The nearest of `path` and its parents that exists, if it is not a folder (a file
// where a folder is wanted); empty otherwise.
std::filesystem::path file_in_the_way(const std::filesystem::path& path) {
  std::error_code ec;
  for (std::filesystem::path p = path; !p.empty(); p = p.parent_path()) {
    if (std::filesystem::exists(p, ec)) return std::filesystem::is_directory(p, ec) ? std::filesystem::path() : p;
    if (p == p.parent_path()) break;
  }
  return {};
}

}  // namespace

void create_output_folder(const std::filesystem::path& dir, const std::string& option) {
  if (const auto file = file_in_the_way(dir); !file.empty()) {
    throw InputError(option, 0,
                     fmt::format("cannot create the folder {}: '{}' is not a folder", dir.string(), file.string()));
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(option, 0, fmt::format("cannot create the folder {}: {}", dir.string(), ec.message()));
}

namespace {
std::filesystem::path partial_name(const std::filesystem::path& p) {
  auto t = p;
  t += ".partial";
  return t;
}
}  // namespace

void OutputFiles::reserve(const std::filesystem::path& path, const std::string& option) {
  auto fail = [&](const std::string& why) {
    throw InputError("command line", 0, fmt::format("{} {}: {}", option, path.string(), why));
  };
  const auto folder = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  std::error_code ec;
  if (const auto file = file_in_the_way(folder); !file.empty())
    fail(fmt::format("'{}' is not a folder", file.string()));
  if (!std::filesystem::is_directory(folder, ec)) fail(fmt::format("the folder '{}' does not exist", folder.string()));
  if (std::filesystem::is_directory(path, ec)) fail("is a folder, expected a file name");
  const auto canonical = std::filesystem::weakly_canonical(path, ec);
  if (std::any_of(targets_.begin(), targets_.end(), [&](const Target& t) { return t.canonical == canonical; })) {
    fail("is already the target of another output");
  }
  // Prove now that the folder takes a file, rather than after a long run.
  const auto probe = partial_name(path);
  {
    std::ofstream out(probe, std::ios::binary | std::ios::trunc);
    if (!out) fail(fmt::format("cannot create files in '{}'", folder.string()));
  }
  std::filesystem::remove(probe, ec);
  targets_.push_back({path, canonical, {}});
}

void OutputFiles::add(const std::filesystem::path& path, std::string content) {
  for (Target& t : targets_) {
    if (t.path == path) {
      t.content = std::move(content);
      return;
    }
  }
  throw std::logic_error("OutputFiles::add: " + path.string() + " was not reserved");
}

void OutputFiles::commit() {
  std::vector<std::filesystem::path> temps;
  auto cleanup = [&] {
    std::error_code ec;
    for (const auto& t : temps) std::filesystem::remove(t, ec);
  };
  for (const Target& t : targets_) {
    temps.push_back(partial_name(t.path));
    std::ofstream out(temps.back(), std::ios::binary | std::ios::trunc);
    out.write(t.content.data(), static_cast<std::streamsize>(t.content.size()));
    out.close();
    if (!out) {
      cleanup();
      throw std::runtime_error(fmt::format("{}: cannot write the file", t.path.string()));
    }
  }
  // Renames within one folder each; the targets were checked before the run, so a
  // failure here means the file system changed under us.
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    std::error_code ec;
    std::filesystem::rename(temps[i], targets_[i].path, ec);
    if (ec) {
      cleanup();
      throw std::runtime_error(fmt::format("{}: cannot write the file ({})", targets_[i].path.string(), ec.message()));
    }
  }
  targets_.clear();
}

}  // namespace afada
