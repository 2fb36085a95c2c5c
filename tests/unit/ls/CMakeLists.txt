reef_gtest(test_ls SOURCES test_ls_geometry.cpp test_ls_contact.cpp test_ls_lists.cpp test_ls_patches.cpp LIBS reef_ls reef_core PHYSICS Feng.*)
reef_gtest(test_ls_sim SOURCES test_ls_box.cpp LIBS reefdem LABELS unit physics)
reef_check_labels()
