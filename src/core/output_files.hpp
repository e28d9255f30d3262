// Writes a run's outputs all or nothing: every file goes to a temporary name beside
// its target first, and only when all were written are they renamed into place.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace afada {

class OutputFiles {
 public:
  // Fails early (InputError) if the folder of `path` does not exist.
  static void check_writable_folder(const std::filesystem::path& path, const std::string& option);

  void add(std::filesystem::path path, std::string content);
  // Throws std::runtime_error naming the file if anything cannot be written; then
  // no target file was touched.
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::string>> files_;
};

}  // namespace afada
