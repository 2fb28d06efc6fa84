# Identification on the arm itself (issue 15): the experiment's plan and the fits, independent
# of what runs the experiment (docs/identification.md).
# The plan alone (no model, no Eigen): ltpd plans the experiment with it.
add_library(ltp_identify_plan src/friction_plan.cpp src/gravity_plan.cpp)
target_include_directories(ltp_identify_plan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
ltp_project_warnings(ltp_identify_plan)

add_library(ltp_identify src/friction_identification.cpp src/friction_analysis.cpp src/config_update.cpp
  src/gravity_identification.cpp)
target_include_directories(ltp_identify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The gravity identification evaluates the host's model (Jacobians, frames).
target_link_libraries(ltp_identify PUBLIC ltp_host ltp_identify_plan ltp_teach PRIVATE Eigen3::Eigen)
ltp_project_warnings(ltp_identify)
