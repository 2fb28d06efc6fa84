# Host side: the coordinator's libraries and programs (Linux, ordinary modern C++).
# Libraries first, then the programs that link them.
#
# ltp_host: robot model (URDF + project config), rigid-body dynamics, admittance, observer gain
# design, end-effector wrench estimation. See docs/host.md.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

# The duplicate-key check every YAML config reader runs (robot, simulation, plant).
add_library(ltp_yaml_checks INTERFACE)
target_include_directories(ltp_yaml_checks INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/yaml/include)
target_link_libraries(ltp_yaml_checks INTERFACE yaml-cpp)

set(LTP_HOST_SOURCES
  src/model.cpp
  src/model_loader.cpp
  src/dynamics.cpp
  src/admittance.cpp
  src/grip_damping.cpp
  src/wrench.cpp
  src/observer_gains.cpp
  src/board_parameters.cpp
  src/admittance_stability.cpp)
# Eigen's run-time allocation guard is compiled into every user of ltp_host (it costs one test
# per allocation, and the per-cycle path makes none), so a test can forbid allocations in the
# library's own code with Eigen::internal::set_is_malloc_allowed(false).
function(ltp_host_library name)
  add_library(${name} ${ARGN} ${LTP_HOST_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC Eigen3::Eigen ltp_fx ltp_joint ltp_protocol PRIVATE PkgConfig::URDFDOM yaml-cpp ltp_yaml_checks)
  target_compile_definitions(${name} PUBLIC EIGEN_RUNTIME_NO_MALLOC)
  ltp_project_warnings(${name})
endfunction()
ltp_host_library(ltp_host)
# The no-allocation tests need Eigen's malloc guard live: it is an eigen_assert, which NDEBUG
# (Release, RelWithDebInfo) compiles out. They run in the tree built without NDEBUG (the asan
# preset: Debug), against ltp_host itself; compiling the Eigen-heavy sources a second time with
# -UNDEBUG in the optimised tree cost several minutes of every CI run.
string(TOUPPER "${CMAKE_BUILD_TYPE}" ltp_build_type)
if(ltp_build_type STREQUAL "DEBUG")
  set(LTP_ALLOCATION_TESTS ON CACHE INTERNAL "Eigen's allocation guard is live in this tree")
else()
  set(LTP_ALLOCATION_TESTS OFF CACHE INTERNAL "Eigen's allocation guard is live in this tree")
endif()

# Orocos KDL as an independent reference for the tests and the benchmark only.
find_package(orocos_kdl REQUIRED)
add_library(ltp_host_kdl_reference kdl_reference/kdl_chain.cpp)
target_include_directories(ltp_host_kdl_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kdl_reference ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(ltp_host_kdl_reference PUBLIC ltp_host ${orocos_kdl_LIBRARIES})
ltp_project_warnings(ltp_host_kdl_reference)
# Benchmarks of the per-cycle path against KDL.
add_subdirectory(bench)

# Teach and replay: demonstration files, waypoints, replay trajectories (docs/teach.md).
add_subdirectory(coordinator)
add_subdirectory(teach)
# Friction identification: plan and fits (docs/identification.md).
add_subdirectory(identify)

# The daemon and its parts (docs/daemon.md), then the programs.
add_subdirectory(can)
add_subdirectory(daemon)
add_subdirectory(apps)
