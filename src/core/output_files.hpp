// Writes a run's outputs all or nothing. Every target is checked before the run
// (its folder exists and is writable, it is not a folder, no two outputs share a
// path), each file goes to a temporary name beside its target, and only when all
// were written are they renamed into place.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace afada {

// Creates the folder `dir` (and its parents) for outputs given by `option`;
// InputError naming both if it cannot.
void create_output_folder(const std::filesystem::path& dir, const std::string& option);

class OutputFiles {
 public:
  // Checks `path` as a target of `option` (InputError naming both if it cannot be
  // written) and reserves it; call for every output before the run starts.
  void reserve(const std::filesystem::path& path, const std::string& option);

  // Content for a reserved path.
  void add(const std::filesystem::path& path, std::string content);
  // Throws std::runtime_error naming the file if anything cannot be written; then
  // no target file was touched.
  void commit();

 private:
  struct Target {
    std::filesystem::path path;
    std::filesystem::path canonical;
    std::string content;
  };
  std::vector<Target> targets_;
};

}  // namespace afada
