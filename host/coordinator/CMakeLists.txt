# ltp_coordinator: the host's per-cycle logic (joint states in, dynamics terms, admittance or
# hold/replay references, Sync + reference frames out, missing-joint safe stop), shared by the
# simulator (ltp-sim) and the daemon (ltpd). See docs/simulation.md.
# The host's modes (include/ltp/coordinator/host_mode.hpp), header only: the daemon's logic
# speaks them without linking the coordinator.
add_library(ltp_host_mode INTERFACE)
target_include_directories(ltp_host_mode INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_library(ltp_coordinator STATIC src/coordinator.cpp src/parameter_download.cpp)
target_include_directories(ltp_coordinator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_coordinator PUBLIC ltp_host_mode ltp_host ltp_protocol ltp_teach)
ltp_project_warnings(ltp_coordinator)
