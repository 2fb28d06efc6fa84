# ltp_sim_plant: the simulated arm (rigid-body integration, LuGre friction, motors, sensors,
# operator hand, wall contact) and its YAML configuration.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

add_library(ltp_sim_plant STATIC
  src/lugre_friction.cpp
  src/motor.cpp
  src/noise.cpp
  src/sensors.cpp
  src/operator_hand.cpp
  src/wall_contact.cpp
  src/plant.cpp
  src/plant_config.cpp)
target_include_directories(ltp_sim_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ltp_sim_plant PUBLIC Eigen3::Eigen PRIVATE yaml-cpp ltp_yaml_checks)
ltp_project_warnings(ltp_sim_plant)
