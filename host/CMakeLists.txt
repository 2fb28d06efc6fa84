# Host side: the coordinator's libraries and programs (Linux, ordinary modern C++).
# Libraries first, then the programs that link them.
#
# ltp_host: robot model (URDF + project config), rigid-body dynamics, admittance, observer gain
# design, end-effector wrench estimation. See docs/host.md.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

add_library(ltp_host
  src/model.cpp
  src/model_loader.cpp
  src/dynamics.cpp)
target_include_directories(ltp_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_host PUBLIC Eigen3::Eigen ltp_fx PRIVATE PkgConfig::URDFDOM yaml-cpp)
# Eigen's run-time allocation guard is compiled into every user of ltp_host (it costs one test
# per allocation, and the per-cycle path makes none), so a test can forbid allocations in the
# library's own code with Eigen::internal::set_is_malloc_allowed(false).
target_compile_definitions(ltp_host PUBLIC EIGEN_RUNTIME_NO_MALLOC)
ltp_project_warnings(ltp_host)

# Orocos KDL as an independent reference for the tests and the benchmark only.
find_package(orocos_kdl REQUIRED)
add_library(ltp_host_kdl_reference kdl_reference/kdl_chain.cpp)
target_include_directories(ltp_host_kdl_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kdl_reference ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(ltp_host_kdl_reference PUBLIC ltp_host ${orocos_kdl_LIBRARIES})
ltp_project_warnings(ltp_host_kdl_reference)

# Teach and replay: demonstration files, waypoints, replay trajectories (docs/teach.md).
add_subdirectory(teach)

add_subdirectory(apps)
