# Shape libraries, the geometry layer and RF-SH virtual grains: unit tests and the small acceptance runs.
if(TARGET reef_rfsh)
  reef_gtest(test_rfsh SOURCES test_rfsh.cpp LIBS reefdem)
  foreach(c stats run errors)
    add_test(NAME rfsh_${c} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_rfsh.py $<TARGET_FILE_DIR:reef-rfsh> ${c})
    set_tests_properties(rfsh_${c} PROPERTIES ENVIRONMENT "${REEF_TEST_ENV}" TIMEOUT 300)
  endforeach()
endif()
