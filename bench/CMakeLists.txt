# Benchmark drivers: bench/bench_*.cpp become build/bin/bench_*; the scripts in
# bench/ run them against a baseline measured in the same run.
file(GLOB _b CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(f IN LISTS _b)
  get_filename_component(n ${f} NAME_WE)
  add_executable(${n} ${f})
  target_link_libraries(${n} PRIVATE reefdem)
endforeach()
