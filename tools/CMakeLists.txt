# Every tools/reef-*.cpp becomes build/bin/reef-*.
file(GLOB _t CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reef-*.cpp)
foreach(f IN LISTS _t)
  get_filename_component(n ${f} NAME_WE)
  add_executable(${n} ${f})
  target_link_libraries(${n} PRIVATE reefdem)
endforeach()
