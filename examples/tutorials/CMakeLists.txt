# Every tutorial exN.cpp becomes build/bin/exN.
file(GLOB _ex CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ex*.cpp)
foreach(f IN LISTS _ex)
  get_filename_component(n ${f} NAME_WE)
  add_executable(${n} ${f})
  target_link_libraries(${n} PRIVATE reefdem)
endforeach()
# ex5 runs the plotting script of this source tree for -collapse_plot.
target_compile_definitions(ex5 PRIVATE REEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
