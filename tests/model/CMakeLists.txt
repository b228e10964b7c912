# model/: the rotors (allocation, saturation, lag).
flatquad_add_test(test_actuator LABEL fast SOURCES test_actuator.cpp)
flatquad_add_test(test_euler_torque_map LABEL fast SOURCES test_euler_torque_map.cpp)
