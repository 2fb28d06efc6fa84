# Simulation: the plant, the firmware in the loop and the timed virtual CAN bus.
#   can/    the timed virtual CAN bus, fault injection, candump logging
#   plant/  arm dynamics integration, friction with stiction, motors, sensors, operator hand
foreach(part can plant)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
