# Rest and friction of single grains against rigid-body closed forms, and a pile at rest (docs/contact.md).
reef_gtest(test_contact SOURCES test_rest.cpp test_pile.cpp test_rolling.cpp LIBS reefdem LABELS unit physics)
reef_check_labels()
