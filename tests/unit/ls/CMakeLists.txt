reef_gtest(test_ls SOURCES test_ls_geometry.cpp test_ls_contact.cpp LIBS reef_ls reef_core)
