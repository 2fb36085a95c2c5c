# Each subsystem keeps its tests in a folder of its own with its CMakeLists.txt.
set(REEF_TESTS_EXCLUDE "" CACHE STRING "Test folders under tests/unit to leave out (developer builds)")
file(GLOB _dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/* ${CMAKE_CURRENT_SOURCE_DIR}/tutorials)
foreach(d IN LISTS _dirs)
  get_filename_component(_n ${d} NAME)
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt AND NOT _n IN_LIST REEF_TESTS_EXCLUDE)
    add_subdirectory(${d})
  endif()
endforeach()
