# Rest and friction of single grains against rigid-body closed forms (docs/contact.md).
reef_gtest(test_contact SOURCES test_rest.cpp LIBS reefdem)
