# Simulation: the plant, the firmware in the loop and the timed virtual CAN bus.
#   can/    the timed virtual CAN bus, fault injection, candump logging
#   plant/  arm dynamics integration, friction with stiction, motors, sensors, operator hand
#   loop/   the firmware in the loop: simulated arm (plant + joint nodes), host coordinator, bus
#   app/    ltp-sim: scenarios (demo, the papers' figures), CSV, plots, results
foreach(part can plant loop app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
