# Tutorial tests: run the executables and check their numbers against
# formulas (scripts use /usr/bin/python3 with numpy and h5py).
function(reef_pytest name script)
  add_test(NAME ${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${ARGN})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${REEF_TEST_ENV}" TIMEOUT 600)
endfunction()

foreach(c linear_wall linear_particle hertz_wall hertz_particle oblique_sliding oblique_sticking)
  reef_pytest(ex2_${c} check_ex2.py $<TARGET_FILE:ex2> ${c})
endforeach()
foreach(c sphere_particle sphere_wall sphere_sdf)
  reef_pytest(ex1_${c} check_ex1.py $<TARGET_FILE:ex1> ${c})
endforeach()
reef_pytest(ex3_ranks_output_restart check_parallel.py $<TARGET_FILE:ex3> ${PROJECT_SOURCE_DIR}/share/options/ex3.opts)
set_tests_properties(ex3_ranks_output_restart PROPERTIES PROCESSORS 2)
reef_pytest(bad_input check_errors.py $<TARGET_FILE_DIR:ex1>)
foreach(c sphere_particle ellipsoid_particle ellipsoid_wall)
  reef_pytest(ex1_ls_${c} check_ex1_ls.py $<TARGET_FILE:ex1> ${c} ${PROJECT_SOURCE_DIR})
endforeach()
