reef_gtest(test_ls SOURCES test_ls_geometry.cpp LIBS reef_ls reef_core)
