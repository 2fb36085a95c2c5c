reef_gtest(test_sh SOURCES test_sh.cpp LIBS reef_sh)
