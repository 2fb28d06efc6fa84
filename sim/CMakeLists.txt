# Simulation: the plant, the firmware in the loop and the timed virtual CAN bus.
#   can/    the timed virtual CAN bus, fault injection, candump logging
#   plant/  arm dynamics integration, friction with stiction, motors, sensors, operator hand
#   loop/   the firmware in the loop: simulated arm (plant + joint nodes), host coordinator, bus
#   app/    ltp-sim: scenarios (demo, the papers' figures), CSV, plots, results
#   apps/   ltp-joint-sim: the simulated arm behind a SocketCAN interface
add_subdirectory(can)
add_subdirectory(plant)
add_subdirectory(loop)
add_subdirectory(app)
add_subdirectory(apps)
