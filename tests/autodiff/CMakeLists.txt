# detail/autodiff/: the forward-mode Dual1 and Dual2 numbers.
flatquad_add_test(test_autodiff LABEL fast SOURCES test_autodiff.cpp)
