ltp_add_gtest(teach_test SOURCES recording_file_test.cpp replay_test.cpp LIBS ltp_teach LABELS "host;teach")
