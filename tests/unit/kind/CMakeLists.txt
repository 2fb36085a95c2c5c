# A shape kind added from the test tree (roundbox/), registered by the test with one call.
reef_gtest(test_kind SOURCES test_kind.cpp roundbox/roundbox.cpp LIBS reefdem LABELS unit PHYSICS Kind.RestsFlat* Kind.PairForces*)
reef_check_labels()
