find_package(GTest REQUIRED)
include(GoogleTest)

# One binary per module; each links the core only unless it tests SUMO.
function(afada_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE afada_core GTest::gtest_main afada_options)
  target_compile_definitions(${name} PRIVATE
    AFADA_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    AFADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AFADA_BINARY="$<TARGET_FILE:afada>")
  add_dependencies(${name} afada)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

afada_test(test_grid_map)
afada_test(test_movingai_scen)
afada_test(test_topology)
afada_test(test_event_queue)
afada_test(test_channel)
afada_test(test_routing_table)
afada_test(test_connection_detector)
afada_test(test_routing_convergence)
afada_test(test_routing_cli)
afada_test(test_grid_world)
afada_test(test_failure_process)
afada_test(test_self_nav_vehicle)
afada_test(test_safety_monitor)
afada_test(test_deadlock_monitor)
afada_test(test_traffic_run)
afada_test(test_scenario)
afada_test(test_run_cli)
afada_test(test_sumo_network)
afada_test(test_mann_whitney)

if(AFADA_WITH_SUMO)
  afada_test(test_sumo_session)
  target_link_libraries(test_sumo_session PRIVATE afada_sumo)
endif()

if(AFADA_WITH_SUMO)
  afada_test(test_sumo_world)
  target_link_libraries(test_sumo_world PRIVATE afada_sumo)
endif()
