ltp_add_gtest(fx_property_test SOURCES fx_property_test.cpp LIBS ltp_fx LABELS "firmware;property")
