# bench/<name>_bench.cpp -> bench_<name>, a Google Benchmark program; tools/dev bench runs them all.
find_package(benchmark REQUIRED)
file(GLOB HILGATE_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${HILGATE_BENCHES})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${name})
  add_executable(bench_${name} ${source})
  target_link_libraries(bench_${name} PRIVATE benchmark::benchmark hilgate_protocol hilgate_models hilgate_warnings)
  if(HILGATE_HARDWARE)
    target_link_libraries(bench_${name} PRIVATE hilgate_bridge)
  endif()
endforeach()
# The bridge latency harness's parts beside its *_bench.cpp (bench/bridge_latency_*.cpp).
target_sources(bench_bridge_latency PRIVATE bridge_latency_a429.cpp bridge_latency_load.cpp)
