#include "core/output_files.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>  // renameat2
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "core/child_process.hpp"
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

// ---- OutputFolder ----------------------------------------------------------------

namespace {

// The files at the top of every folder an afada command writes: `run` and
// `parking native` (metrics.json), `parking compare` (compare.json), `experiment`
// (summary.json; trials.csv for one worker's or one trial's), `parking capacity`
// (capacity.json).
constexpr std::array<const char*, 5> kOutputMarks{"metrics.json", "summary.json", "compare.json", "trials.csv",
                                                  "capacity.json"};

// Whether `folder` is `path` or one of its parents (both canonical).
bool within(const std::filesystem::path& path, const std::filesystem::path& folder) {
  for (std::filesystem::path p = path; !p.empty(); p = p.parent_path()) {
    if (p == folder) return true;
    if (p == p.parent_path()) break;
  }
  return false;
}

}  // namespace

bool is_afada_output_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::any_of(kOutputMarks.begin(), kOutputMarks.end(),
                     [&](const char* f) { return std::filesystem::is_regular_file(dir / f, ec); });
}

OutputFolder::OutputFolder(const std::filesystem::path& target, const std::string& option) : target_(target) {
  namespace fs = std::filesystem;
  auto fail = [&](const std::string& why) {
    throw InputError("command line", 0, fmt::format("{} {}: {}", option, target.string(), why));
  };
  if (target.empty()) fail("expected a folder name");
  std::error_code ec;
  resolved_ = fs::weakly_canonical(fs::absolute(target, ec), ec);
  if (resolved_.filename().empty()) resolved_ = resolved_.parent_path();  // "out/"
  if (ec || resolved_.filename().empty() || resolved_ == resolved_.root_path()) fail("cannot be replaced as a whole");
  // A folder that holds the working folder cannot be put aside whole.
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec);
  if (within(cwd, resolved_)) fail("holds the current folder: give a folder beside it or below it");
  if (fs::exists(resolved_, ec)) {
    if (!fs::is_directory(resolved_, ec)) fail("is a file, expected a folder");
    if (!fs::is_empty(resolved_, ec) && !is_afada_output_folder(resolved_)) {
      fail(
          "holds files that afada did not write (no metrics.json, summary.json, compare.json, trials.csv or capacity.json), and "
          "an output folder is replaced whole: give a new or empty folder");
    }
  }
  create_output_folder(resolved_.parent_path(), option);
  try {
    scratch_ = std::make_unique<ScratchDir>(resolved_.parent_path(),
                                            fmt::format(".{}.partial-", resolved_.filename().string()));
  } catch (const std::exception& e) {
    fail(e.what());
  }
  // mkdtemp makes the folder for its owner alone; an output folder gets what
  // mkdir would give it.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  fs::permissions(scratch_->path(), static_cast<fs::perms>(0777 & ~mask), ec);
}

OutputFolder::~OutputFolder() = default;

void OutputFolder::refuse_input_inside(const std::filesystem::path& input, const std::string& what) const {
  std::error_code ec;
  const auto in = std::filesystem::weakly_canonical(std::filesystem::absolute(input, ec), ec);
  if (within(in, resolved_)) {
    throw InputError("command line", 0,
                     fmt::format("--out {}: holds {} {}, and an output folder is replaced whole: write the "
                                 "outputs to another folder",
                                 target_.string(), what, input.string()));
  }
}

const std::filesystem::path& OutputFolder::path() const {
  if (!scratch_) throw std::logic_error("OutputFolder::path after commit");
  return scratch_->path();
}

void OutputFolder::commit() {
  namespace fs = std::filesystem;
  if (!scratch_) throw std::logic_error("OutputFolder::commit twice");
  const fs::path& scratch = scratch_->path();
  auto fail = [&](int err) {
    throw std::runtime_error(
        fmt::format("{}: cannot put the output folder in place ({})", target_.string(), std::strerror(err)));
  };
  std::error_code ec;
  if (!fs::exists(resolved_, ec)) {
    if (::rename(scratch.c_str(), resolved_.c_str()) != 0) fail(errno);
  } else if (::renameat2(AT_FDCWD, scratch.c_str(), AT_FDCWD, resolved_.c_str(), RENAME_EXCHANGE) != 0) {
    if (errno != EINVAL && errno != ENOSYS) fail(errno);
    // No exchange on this file system: the old folder goes aside (a scratch folder
    // of its own, removed with what it holds), then the new one in its place.
    const ScratchDir aside(resolved_.parent_path(), fmt::format(".{}.old-", resolved_.filename().string()));
    if (::rename(resolved_.c_str(), aside.path().c_str()) != 0) fail(errno);
    if (::rename(scratch.c_str(), resolved_.c_str()) != 0) {
      const int err = errno;
      ::rename(aside.path().c_str(), resolved_.c_str());
      fail(err);
    }
  }
  // After an exchange the scratch name holds the previous folder: removed with it.
  scratch_.reset();
}

}  // namespace afada
