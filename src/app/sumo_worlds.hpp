// The SUMO backend as the library's studies take it (the core links no SUMO): the
// world of each run, made by sumo/sumo_backend.hpp, for the paper's experiment,
// the capacity study and the parking comparison.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "experiments/paper_experiment.hpp"
#include "parking/capacity_study.hpp"
#include "parking/compare_study.hpp"

namespace afada {

// Each trial writes its SUMO network into `dir` (one SUMO run at a time per
// process). A worker process, one of --jobs of them, uses one thread: the cores are
// taken.
WorldMaker experiment_world_maker(const std::filesystem::path& dir, bool two_threads);
// What summary.json says of SUMO's vehicle.
nlohmann::ordered_json sumo_details();

// One SUMO world per afada run of a capacity study, in the run's folder.
parking::CapacityWorldMaker capacity_world_maker(bool two_threads);

// The afada rows' world of `parking compare`: SUMO's for backend "sumo" (its
// oracles' collisions, and its longest move for the bound), else the grid's.
parking::CompareWorld compare_world(const std::string& backend);

}  // namespace afada
