// Writes a run's outputs all or nothing. Every target is checked before the run
// (its folder exists and is writable, it is not a folder, no two outputs share a
// path), each file goes to a temporary name beside its target, and only when all
// were written are they renamed into place. A command whose output is a whole
// folder (`run`, `parking native`, `parking compare`, `experiment`) writes it as
// an OutputFolder.
#pragma once

#include <filesystem>
#include <memory>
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

class ScratchDir;

// A command's output folder, all or nothing. The command writes into a scratch
// folder beside the target (.NAME.partial-XXXXXX, on the same file system; a
// ScratchDir, so an exception or an interrupt removes it), and commit() puts it in
// the target's place whole: one atomic exchange where the file system has it
// (renameat2), so the target holds the previous complete folder or the new one,
// never a mix and never a part.
//
// An existing target is replaced whole if it is empty or an afada output folder
// (it holds one of the files every such command writes at its top: metrics.json,
// summary.json, compare.json, trials.csv or capacity.json); a folder holding other files is
// refused (InputError naming `option`), so a command never deletes files it did not
// write. Construct it after the input checks and before any work: the checks of the
// target are part of them.
class OutputFolder {
 public:
  OutputFolder(const std::filesystem::path& target, const std::string& option);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Where the command writes: the scratch folder, until commit().
  const std::filesystem::path& path() const;
  // The target as given.
  const std::filesystem::path& target() const { return target_; }
  // Puts the scratch folder in the target's place; std::runtime_error if it cannot
  // (then the target is as it was).
  void commit();
  // InputError if `input` (a file or folder the command reads, named `what`) lies
  // in the target, which the commit would replace.
  void refuse_input_inside(const std::filesystem::path& input, const std::string& what) const;

 private:
  std::filesystem::path target_;    // as given, for messages
  std::filesystem::path resolved_;  // absolute, symbolic links resolved
  std::unique_ptr<ScratchDir> scratch_;
};

// Whether `dir` is a folder an afada command wrote (see OutputFolder).
bool is_afada_output_folder(const std::filesystem::path& dir);

}  // namespace afada
