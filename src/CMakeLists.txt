# afada_core: everything that does not need SUMO (maps, topology, time, channel,
# cells, worlds, monitors, experiments). Most tests link only this.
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
  core/memory_size.cpp
  cells/routing_table.cpp
  cells/connection_detector.cpp
  cells/cell.cpp
  cells/cell_network.cpp
  cells/recompute_pipeline.cpp
  cells/cell_reservation.cpp
  cells/cell_inheritance.cpp
  cells/cell_booking.cpp
  monitors/routing_checker.cpp
  monitors/convergence_tracker.cpp
  monitors/safety_monitor.cpp
  monitors/deadlock_monitor.cpp
  worlds/world.cpp
  worlds/grid_world.cpp
  worlds/failure_process.cpp
  vehicles/self_nav_vehicle.cpp
  vehicles/guided_vehicle.cpp
  experiments/scripted_event.cpp
  experiments/routing_run.cpp
  experiments/routing_report.cpp
  experiments/scenario.cpp
  experiments/traffic_run.cpp
  experiments/traffic_report.cpp
  experiments/run_record.cpp
  parking/lot_generator.cpp
  parking/lot_layouts.cpp
  parking/lot_aisles.cpp
  parking/lot_comb.cpp
  parking/parking_report.cpp
  parking/demand.cpp  # reads SUMO route files with expat
  parking/sumo_native.cpp  # writes SUMO files and runs the sumo program; no libsumo
  parking/capacity_rule.cpp
  parking/capacity_study.cpp
  parking/capacity_table.cpp
  parking/capacity_plot.cpp
  parking/capacity_runner.cpp  # worker processes of afada for --jobs
  parking/lot_demand.cpp
  parking/compare_study.cpp
  stats/mann_whitney.cpp
  stats/summary.cpp
  experiments/box_plot.cpp
  experiments/paper_experiment.cpp
  experiments/paper_summary.cpp
  experiments/experiment_run.cpp  # worker processes of afada for --jobs on SUMO
  experiments/step_attribution.cpp
  experiments/heat_map.cpp
  sumo/programs.cpp
  sumo/sumo_network.cpp  # writes XML and runs netconvert; no libsumo
  sumo/sumo_pictures.cpp  # runs sumo-gui and convert; no libsumo
)
target_include_directories(afada_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afada_core
  PUBLIC Boost::graph fmt::fmt nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE yaml-cpp EXPAT::EXPAT
  PRIVATE afada_options)

# afada_sumo: the SUMO adapter, the only code that links libsumo and libtraci.
if(AFADA_WITH_SUMO)
  add_library(afada_sumo
    sumo/sumo_api.cpp
    sumo/sumo_api_libsumo.cpp  # libsumo's namespace
    sumo/sumo_api_traci.cpp  # libtraci's (the same headers with LIBTRACI defined)
    sumo/sumo_session.cpp
    sumo/sumo_world.cpp
    sumo/sumo_backend.cpp)
  target_link_libraries(afada_sumo PUBLIC afada_core SUMO::libsumocpp SUMO::libtracicpp PRIVATE afada_options)
endif()

add_executable(afada app/main.cpp app/routing_command.cpp app/run_command.cpp app/net_command.cpp app/parking_command.cpp
  app/capacity_command.cpp app/experiment_command.cpp app/sumo_worlds.cpp)
target_link_libraries(afada PRIVATE afada_core CLI11::CLI11 afada_options)
if(AFADA_WITH_SUMO)
  target_link_libraries(afada PRIVATE afada_sumo)
endif()
target_compile_definitions(afada PRIVATE AFADA_VERSION="${PROJECT_VERSION}")
