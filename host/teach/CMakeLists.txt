# Teach and replay: crash-safe demonstration files, waypoint reduction, replay trajectories.
add_library(ltp_teach src/recording_file.cpp src/replay.cpp)
target_include_directories(ltp_teach PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_teach PRIVATE ltp_crc)
ltp_project_warnings(ltp_teach)
