// Running a capacity study's runs so that an interrupted study resumes where it
// stopped: a work folder (plan.json: the study's parameters and shard; rows/: one
// small CSV per finished run, each put in place whole by a rename) kept beside
// --out until the outputs are complete, and the runs done in this process or in
// worker processes of afada (`--jobs N`: libsumo runs one simulation per process),
// each worker one run. docs/capacity.md describes the folder.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "parking/capacity_study.hpp"

namespace afada::parking {

// What the work folder's plan.json holds: the parameters and the shard.
nlohmann::ordered_json work_plan(const nlohmann::ordered_json& parameters, const Shard& shard);

// InputError naming `dir` if it holds the work of another study (or another
// shard), or is a file. Writes nothing: call with the other input checks.
void check_work_folder(const std::filesystem::path& dir, const nlohmann::ordered_json& plan);
// Creates the folder and its plan.json if missing.
void open_work_folder(const std::filesystem::path& dir, const nlohmann::ordered_json& plan);
// The plan.json of a work folder (for a worker process); InputError if none.
nlohmann::ordered_json read_work_plan(const std::filesystem::path& dir);

// The finished runs in the folder, by index (with their wall clock).
std::map<std::size_t, CapacityRow> finished_runs(const std::filesystem::path& dir, const CapacityParams& p);
// Puts one run's row into the folder (rows/<index>.csv, written beside and renamed).
void store_run(const std::filesystem::path& dir, const CapacityRow& row, const CapacityParams& p);

struct StudyProgress {
  std::size_t total = 0;      // runs of this process's part of the study
  std::size_t done = 0;       // of them finished, resumed ones included
  std::size_t resumed = 0;    // found finished in the work folder
  std::size_t unbounded = 0;  // done runs whose queue grew or that gridlocked
  std::size_t errors = 0;     // runs that failed (SUMO crashed, a worker died)
  double left_s = -1.0;       // wall time left at this pace; < 0: not known yet
};

struct StudyRunner {
  unsigned jobs = 1;  // 1: in this process; > 1: that many worker processes at once
  CapacityWorldMaker make_world;
  // The command line of a worker process running run `index` of the work folder
  // (argv[0] first; started as /proc/self/exe).
  std::function<std::vector<std::string>(std::size_t index)> worker_argv;
  std::function<void(const StudyProgress&)> progress;  // after each run
};

// Runs those of `runs` that the work folder has not finished, storing each row as
// it ends. std::runtime_error after the runs under way have ended if any failed
// (the finished ones stay in the folder, for the same command to resume).
void run_study(const CapacityParams& p, const std::vector<StudyLot>& lots, const std::vector<CapacityRunSpec>& runs,
               const std::filesystem::path& work, const StudyRunner& runner);

// One run into the work folder (what a worker process does): its files in a
// scratch folder inside `work`, removed after.
CapacityRow run_into_work(const CapacityParams& p, const std::vector<StudyLot>& lots, const CapacityRunSpec& t,
                          const std::filesystem::path& work, const CapacityWorldMaker& make_world);

}  // namespace afada::parking
