# reef_module(NAME DIRS d1 d2 ... [DEPENDS m1 m2 ...])
# One static library per subsystem, from every .cpp under the listed folders of
# src/. Modules are kept apart so that each builds and tests on its own.
function(reef_module name)
  cmake_parse_arguments(M "" "" "DIRS;DEPENDS" ${ARGN})
  set(srcs)
  foreach(d IN LISTS M_DIRS)
    file(GLOB_RECURSE s CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${d}/*.cpp)
    list(APPEND srcs ${s})
  endforeach()
  add_library(${name} STATIC ${srcs})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC reef_deps ${M_DEPENDS})
endfunction()

# reef_gtest(NAME SOURCES... LIBS libs...) : a GoogleTest executable whose
# main() initialises PETSc; each TEST becomes one ctest entry.
function(reef_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} ${PROJECT_SOURCE_DIR}/tests/unit/gtest_petsc_main.cpp)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests/unit)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests
    PROPERTIES ENVIRONMENT "${REEF_TEST_ENV}" DISCOVERY_TIMEOUT 60)
endfunction()
