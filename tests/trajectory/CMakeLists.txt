# trajectory/: the B-spline flat outputs in time and their piecewise-polynomial copy.
flatquad_add_test(test_piecewise_polynomial_jet LABEL fast SOURCES test_piecewise_polynomial_jet.cpp)
# The shared-basis jets of FlatTrajectory equal the per-call evaluation bit for bit.
flatquad_add_test(test_flat_trajectory_jet LABEL fast SOURCES test_flat_trajectory_jet.cpp)
