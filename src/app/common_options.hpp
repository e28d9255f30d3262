// What every command's wiring shares: a subcommand whose options fill one struct
// and whose callback runs the command on it, and the options several commands
// take alike (-q, --backend, --rule, a merge's shard folders).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

namespace afada {

// A subcommand `name` of `parent`: its options go into the returned struct, and
// when it is given, `run(options)` sets `exit_code`.
template <typename Options, typename Run>
std::pair<CLI::App*, std::shared_ptr<Options>> add_command(CLI::App& parent, const std::string& name,
                                                           const std::string& about, int& exit_code, Run run,
                                                           std::shared_ptr<Options> o = std::make_shared<Options>()) {
  CLI::App* cmd = parent.add_subcommand(name, about);
  cmd->callback([o, run, &exit_code] { exit_code = run(*o); });
  return {cmd, o};
}

inline void add_quiet_flag(CLI::App* cmd, bool& quiet, const std::string& help = "print nothing but errors") {
  cmd->add_flag("-q,--quiet", quiet, help);
}

// --backend: grid or sumo, the default shown.
inline CLI::Option* add_backend_option(CLI::App* cmd, std::string& backend, const std::string& help) {
  return cmd->add_option("--backend", backend, help)->check(CLI::IsMember({"grid", "sumo"}))->capture_default_str();
}

// --rule: the traffic rule of a parking study's afada runs (a scenario's
// protocol.tie_break).
inline CLI::Option* add_rule_option(CLI::App* cmd, std::string& rule, const std::string& help) {
  return cmd->add_option("--rule", rule, help)
      ->check(CLI::IsMember({"priority", "random", "inherit"}))
      ->capture_default_str();
}

// A merge of shards: the shards' --out folders and the merged outputs' folder.
struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out_dir;
  bool quiet = false;
};
inline void add_merge_options(CLI::App* cmd, MergeOptions& o, const std::string& out_help) {
  cmd->add_option("DIR", o.dirs, "the shards' --out folders, all of them")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o.out_dir, out_help)->required();
  add_quiet_flag(cmd, o.quiet);
}

}  // namespace afada
