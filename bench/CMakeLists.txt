find_package(benchmark REQUIRED)
add_executable(bench_routing bench_routing.cpp)
target_link_libraries(bench_routing PRIVATE afada_core benchmark::benchmark afada_options)
