reef_gtest(test_sh SOURCES test_sh.cpp LIBS reef_sh)
# SH particles in the contact tutorial and the fitting tool (formulas, not runs: see the script).
foreach(c sphere_particle sh_vs_ls stick_wall)
  add_test(NAME sh_ex1_${c} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_ex1_sh.py $<TARGET_FILE:ex1> ${c})
  set_tests_properties(sh_ex1_${c} PROPERTIES ENVIRONMENT "${REEF_TEST_ENV}" TIMEOUT 300)
endforeach()
add_test(NAME sh_shfit_mesh COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_ex1_sh.py $<TARGET_FILE:reef-shfit> shfit_mesh)
set_tests_properties(sh_shfit_mesh PROPERTIES ENVIRONMENT "${REEF_TEST_ENV}" TIMEOUT 300)
# SH grains in ex1 against the formulas; the fitting tool on a mesh.
reef_labels(LABELS physics TESTS sh_ex1_sphere_particle sh_ex1_sh_vs_ls sh_ex1_stick_wall)
reef_labels(LABELS unit TESTS sh_shfit_mesh)
reef_check_labels()
