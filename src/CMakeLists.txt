# Core: object model, sphere shape, contact laws, integrators, swarm, pair pipeline, I/O, Sim;
# register (the core's registration) sits above them all.
reef_module(reef_core DIRS sys shape/interface shape/impls/sphere contact integrator
  detector wall generator swarm interaction sim io register)

# Geometry shared by the shapes and the image pipeline: meshes, distance transform, iso-surfaces.
reef_module(reef_geom DIRS geom DEPENDS reef_core)
# Shape types and the image pipeline build as modules of their own on top of the core.
set(REEF_MODULES reef_core reef_geom)
foreach(m ls sh)
  file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shape/impls/${m}/*.cpp)
  if(_s)
    reef_module(reef_${m} DIRS shape/impls/${m} DEPENDS reef_geom)
    list(APPEND REEF_MODULES reef_${m})
  endif()
endforeach()
file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/image/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/morph/*.cpp)
if(_s)
  reef_module(reef_image DIRS image morph DEPENDS reef_geom)
  target_link_libraries(reef_image PUBLIC TIFF::TIFF)
  list(APPEND REEF_MODULES reef_image)
endif()
# RF-SH virtual grains: SH statistics of a library, sampled; morphology by the CT definitions.
if(TARGET reef_sh AND TARGET reef_image)
  reef_module(reef_rfsh DIRS rfsh DEPENDS reef_sh reef_image)
  list(APPEND REEF_MODULES reef_rfsh)
endif()
# Scenes: laboratory tests as objects over Sim (the column collapse of ex5).
reef_module(reef_scene DIRS scene DEPENDS reef_core)
list(APPEND REEF_MODULES reef_scene)
set(REEF_MODULES ${REEF_MODULES} PARENT_SCOPE)

# libreefdem: every module plus the package initialisation that registers all types.
add_library(reefdem STATIC reefdem/reefinit.cpp reefdem/surface.cpp)
target_include_directories(reefdem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(m IN LISTS REEF_MODULES)
  string(TOUPPER ${m} _M)
  target_compile_definitions(reefdem PRIVATE HAVE_${_M}=1)
endforeach()
target_link_libraries(reefdem PUBLIC ${REEF_MODULES})
