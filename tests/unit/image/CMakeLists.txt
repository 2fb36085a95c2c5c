# CT image pipeline and morphology: unit tests, the synthetic-volume acceptance run, ex4.
reef_gtest(test_image SOURCES test_morph.cpp test_ct.cpp LIBS reef_image SLOW SyntheticCT.VolumesPorosityAndDescriptors)
if(TARGET ex4)
  add_test(NAME ex4_small COMMAND ${CMAKE_COMMAND} -E env ${REEF_TEST_ENV}
    ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_ex4.py $<TARGET_FILE:ex4> ${PROJECT_SOURCE_DIR}/share/options/ex4.opts ${CMAKE_CURRENT_BINARY_DIR}/ex4_out)
  set_tests_properties(ex4_small PROPERTIES TIMEOUT 120)
endif()
if(TARGET reef-ct)
  add_test(NAME reef_ct_bad_input COMMAND ${CMAKE_COMMAND} -E env ${REEF_TEST_ENV}
    ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_reef_ct.py $<TARGET_FILE:reef-ct>)
  set_tests_properties(reef_ct_bad_input PROPERTIES TIMEOUT 300)
endif()
# The pipeline runs: ex4 against its exact truth, reef-ct on bad input.
reef_labels(LABELS unit TESTS ex4_small reef_ct_bad_input)
reef_check_labels()
