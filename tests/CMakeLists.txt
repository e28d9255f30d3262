find_package(GTest REQUIRED)
include(GoogleTest)

# One binary per module, linking the library of the layer it tests
# (src/CMakeLists.txt). CLI marks a test that runs the `afada` binary: only those
# get AFADA_BINARY and wait for the binary to be built.
function(afada_test name)
  cmake_parse_arguments(T "CLI" "" "LINK" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${T_LINK} GTest::gtest_main afada_options)
  target_compile_definitions(${name} PRIVATE
    AFADA_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    AFADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(T_CLI)
    target_compile_definitions(${name} PRIVATE AFADA_BINARY="$<TARGET_FILE:afada>")
    add_dependencies(${name} afada)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# The layer order of src/ (docs/architecture.md): reads the tree, links no layer.
afada_test(test_layers)

# The tests of the `afada` command alone link no layer.
set(cli_only fmt::fmt nlohmann_json::nlohmann_json)

afada_test(test_child_process CLI LINK afada_core)
afada_test(test_output_folder LINK afada_core)
afada_test(test_interrupted_runs CLI LINK afada_core)
afada_test(test_grid_map LINK afada_core)
afada_test(test_movingai_scen LINK afada_core)
afada_test(test_topology LINK afada_core)
afada_test(test_event_queue LINK afada_core)
afada_test(test_side_thread LINK afada_core)
afada_test(test_block_pool LINK afada_core)
afada_test(test_channel LINK afada_core)
afada_test(test_routing_table LINK afada_cells)
afada_test(test_connection_detector LINK afada_cells)
afada_test(test_routing_convergence LINK afada_sim)
afada_test(test_recompute_pipeline LINK afada_sim)
afada_test(test_cell_round LINK afada_cells)
afada_test(test_routing_cli CLI LINK ${cli_only})
afada_test(test_routing_destinations CLI LINK afada_sim)
afada_test(test_grid_world LINK afada_worlds)
afada_test(test_failure_process LINK afada_cells)
afada_test(test_self_nav_vehicle LINK afada_vehicles afada_monitors)  # the safety monitor checks it
afada_test(test_safety_monitor LINK afada_monitors)
afada_test(test_deadlock_monitor LINK afada_monitors)
afada_test(test_traffic_run LINK afada_sim)
afada_test(test_inheritance_rule LINK afada_parking)
afada_test(test_lifelong LINK afada_sim)
afada_test(test_parking_search LINK afada_parking)
afada_test(test_scenario LINK afada_sim)
afada_test(test_run_cli CLI LINK ${cli_only})
afada_test(test_sumo_network CLI LINK afada_sumo_files)
afada_test(test_parking_lot CLI LINK afada_parking)
afada_test(test_parking_layouts CLI LINK afada_parking)
afada_test(test_parking_demand CLI LINK afada_sim)
afada_test(test_parking_native CLI LINK afada_parking)
afada_test(test_parking_compare CLI LINK ${cli_only})
afada_test(test_golden_runs CLI LINK afada_core)
afada_test(test_capacity_rule LINK afada_parking)
afada_test(test_capacity CLI LINK ${cli_only})
afada_test(test_capacity_cluster CLI LINK ${cli_only})
afada_test(test_mann_whitney LINK afada_stats)
afada_test(test_summary LINK afada_stats)
afada_test(test_paper_fields LINK afada_core)
afada_test(test_paper_experiment CLI LINK afada_experiments)
afada_test(test_step_attribution LINK afada_experiments)
afada_test(test_suspicion LINK afada_sim)

if(AFADA_WITH_SUMO)
  afada_test(test_sumo_session LINK afada_sumo)
  afada_test(test_sumo_world LINK afada_sumo)
endif()

# The SUMO world's parts apart from SUMO (tests/fake_sumo_api.hpp).
if(AFADA_WITH_SUMO)
  afada_test(test_footprint_oracle LINK afada_sumo)
  afada_test(test_replay_recorder LINK afada_sumo)
  afada_test(test_sumo_gui_view LINK afada_sumo)
  afada_test(test_step_profiler LINK afada_sumo)
endif()

# The scenario fuzzer (tests/scenario_fuzz.hpp): grid cases and a SUMO sample.
if(AFADA_WITH_SUMO)
  afada_test(test_fuzz LINK afada_sumo afada_parking)
endif()
