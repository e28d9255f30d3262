# One library per layer, each linking only the layers below it (docs/architecture.md;
# tests/test_layers.cpp checks the includes against the same order). From the bottom:
# core, stats, worlds, cells, vehicles, monitors, sumo_files, sim, parking,
# experiments, sumo (the only code that links libsumo and libtraci), app.

# afada_core: maps, topology, time, the channel, output files, child processes, shards.
add_library(afada_core
  core/ids.cpp
  core/rng.cpp
  core/input_error.cpp
  core/grid_map.cpp
  core/movingai_scen.cpp
  core/topology.cpp
  core/event_queue.cpp
  core/side_thread.cpp
  core/block_pool.cpp
  core/channel.cpp
  core/output_files.cpp
  core/child_process.cpp  # the one way to run another program
  core/interrupt_handler.cpp
  core/memory_size.cpp
  core/xml_reader.cpp  # expat
  core/shard.cpp)
target_include_directories(afada_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afada_core
  PUBLIC Boost::graph fmt::fmt nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE EXPAT::EXPAT afada_options)

# afada_stats: the statistics of the evaluations and their box plots.
add_library(afada_stats
  stats/mann_whitney.cpp
  stats/wilcoxon_signed_rank.cpp
  stats/summary.cpp
  stats/box_plot.cpp)
target_link_libraries(afada_stats PUBLIC afada_core PRIVATE afada_options)

# afada_worlds: the World interface, the built-in grid backend, the failure process.
add_library(afada_worlds
  worlds/world.cpp
  worlds/grid_world.cpp
  worlds/failure_process.cpp)
target_link_libraries(afada_worlds PUBLIC afada_core PRIVATE afada_options)

# afada_cells: the protocol's cells (routing, reservation, inheritance).
add_library(afada_cells
  cells/routing_table.cpp
  cells/connection_detector.cpp
  cells/cell_messages.cpp
  cells/cell_routing.cpp
  cells/cell.cpp
  cells/cell_network.cpp
  cells/recompute_pipeline.cpp
  cells/cell_reservation.cpp
  cells/cell_reservation_asks.cpp
  cells/cell_inheritance.cpp
  cells/bay_booking.cpp)
target_link_libraries(afada_cells PUBLIC afada_worlds PRIVATE afada_options)

# afada_vehicles: the guided vehicle and the self-nav baseline.
add_library(afada_vehicles
  vehicles/self_nav_vehicle.cpp
  vehicles/guided_vehicle.cpp)
target_link_libraries(afada_vehicles PUBLIC afada_cells PRIVATE afada_options)

# afada_monitors: the checkers that judge a run from the world's events and the tables.
add_library(afada_monitors
  monitors/routing_checker.cpp
  monitors/convergence_tracker.cpp
  monitors/safety_monitor.cpp
  monitors/deadlock_monitor.cpp)
target_link_libraries(afada_monitors PUBLIC afada_cells PRIVATE afada_options)

# afada_sumo_files: SUMO's files and programs; no libsumo.
add_library(afada_sumo_files
  sumo_files/programs.cpp
  sumo_files/sumo_network.cpp)  # writes XML and runs netconvert
target_link_libraries(afada_sumo_files PUBLIC afada_core PRIVATE afada_options)

# afada_sim: what every run needs: the scenario (and a lot's demand), the traffic
# and routing runs, their reports, scripted events.
add_library(afada_sim
  sim/scripted_event.cpp
  sim/routing_run.cpp
  sim/routing_report.cpp
  sim/demand.cpp  # Poisson arrivals, or a SUMO route file read with core/xml_reader.hpp
  sim/scenario.cpp
  sim/scenario_parking.cpp
  sim/scenario_finalize.cpp
  sim/traffic_run.cpp
  sim/traffic_report.cpp)
target_link_libraries(afada_sim
  PUBLIC afada_monitors afada_vehicles afada_sumo_files
  PRIVATE yaml-cpp afada_options)

# afada_parking: generated lots, the SUMO-native baseline, the capacity study.
add_library(afada_parking
  parking/lot_generator.cpp
  parking/lot_layouts.cpp
  parking/lot_aisles.cpp
  parking/lot_comb.cpp
  parking/parking_report.cpp
  parking/sumo_native.cpp  # writes SUMO files and runs the sumo program; no libsumo
  parking/native_outputs.cpp
  parking/capacity_rule.cpp
  parking/capacity_study.cpp
  parking/capacity_table.cpp
  parking/capacity_plot.cpp
  parking/capacity_runner.cpp  # worker processes of afada for --jobs
  parking/lot_demand.cpp
  parking/compare_study.cpp)
target_link_libraries(afada_parking PUBLIC afada_sim afada_stats PRIVATE afada_options)

# afada_experiments: the paper's evaluation (§V).
add_library(afada_experiments
  experiments/paper_experiment.cpp
  experiments/paper_merge.cpp
  experiments/paper_summary.cpp
  experiments/experiment_run.cpp  # worker processes of afada for --jobs on SUMO
  experiments/run_record.cpp  # a run's metrics.json, with the parking section of a lot's run
  experiments/step_attribution.cpp
  experiments/heat_map.cpp)
target_link_libraries(afada_experiments PUBLIC afada_sim afada_stats afada_parking PRIVATE afada_options)

# afada_sumo: the SUMO adapter, the only code that links libsumo and libtraci.
if(AFADA_WITH_SUMO)
  add_library(afada_sumo
    sumo/sumo_api.cpp
    sumo/sumo_api_libsumo.cpp  # libsumo's namespace
    sumo/sumo_api_traci.cpp  # libtraci's (the same headers with LIBTRACI defined)
    sumo/sumo_session.cpp
    sumo/sumo_world_params.cpp
    sumo/sumo_pictures.cpp  # drives sumo-gui through libtraci, runs convert
    sumo/sumo_world.cpp
    sumo/footprint_oracle.cpp
    sumo/sumo_gui_view.cpp
    sumo/replay_recorder.cpp
    sumo/step_profiler.cpp
    sumo/sumo_backend.cpp)
  target_link_libraries(afada_sumo PUBLIC afada_sim SUMO::libsumocpp SUMO::libtracicpp PRIVATE afada_options)
endif()

add_executable(afada app/main.cpp app/routing_command.cpp app/run_command.cpp app/net_command.cpp app/parking_command.cpp
  app/capacity_command.cpp app/experiment_command.cpp app/sumo_worlds.cpp)
target_link_libraries(afada PRIVATE afada_parking afada_experiments CLI11::CLI11 afada_options)
if(AFADA_WITH_SUMO)
  target_link_libraries(afada PRIVATE afada_sumo)
endif()
target_compile_definitions(afada PRIVATE AFADA_VERSION="${PROJECT_VERSION}")
