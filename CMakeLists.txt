cmake_minimum_required(VERSION 3.20)
project(ReefDEM VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Debian 12 packages only (scripts/install-deps installs them).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc>=3.18)
# PETSc.pc does not carry HDF5's include path, which petscviewerhdf5.h needs.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(TIFF REQUIRED)
find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
if(NOT Python3_EXECUTABLE STREQUAL "/usr/bin/python3" AND EXISTS /usr/bin/python3)
  # Debian's numpy/matplotlib/h5py install for /usr/bin/python3 only.
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()

# Everything the library and its users compile against.
add_library(reef_deps INTERFACE)
target_include_directories(reef_deps INTERFACE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(reef_deps INTERFACE PkgConfig::PETSC PkgConfig::HDF5 MPI::MPI_CXX
  Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(reef_deps INTERFACE -Wall -Wextra -Wno-unused-parameter)

include(cmake/ReefModule.cmake)
add_subdirectory(src)

enable_testing()
set(REEF_MPIEXEC ${MPIEXEC_EXECUTABLE})
set(REEF_TEST_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
add_subdirectory(examples/tutorials)
add_subdirectory(tools)
add_subdirectory(tests)
add_subdirectory(bench)
