# Each subsystem keeps its tests in a folder of its own with its CMakeLists.txt.
set(REEF_TESTS_EXCLUDE "" CACHE STRING "Test folders under tests/unit to leave out (developer builds)")
file(GLOB _dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/* ${CMAKE_CURRENT_SOURCE_DIR}/tutorials)
foreach(d IN LISTS _dirs)
  get_filename_component(_n ${d} NAME)
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt AND NOT _n IN_LIST REEF_TESTS_EXCLUDE)
    add_subdirectory(${d})
  endif()
endforeach()

# Layout rules of the tree (docs/architecture.md): no private header in a public one, no
# options set from code, functions of at most 150 lines, short ex5 and architecture page,
# the labels unit, physics and mpi (also as `ctest --print-labels` lists them here).
add_test(NAME layout_rules COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layout.py ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR})
set_tests_properties(layout_rules PROPERTIES LABELS unit TIMEOUT 300)
