# Every tutorial exN.cpp becomes build/bin/exN.
file(GLOB _ex CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ex*.cpp)
foreach(f IN LISTS _ex)
  get_filename_component(n ${f} NAME_WE)
  add_executable(${n} ${f})
  target_link_libraries(${n} PRIVATE reefdem)
endforeach()
