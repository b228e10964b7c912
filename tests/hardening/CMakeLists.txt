# Hardening (issue 7): failure paths of the solvers, the integrator and the controllers, the
# command-line tools under failures and signals, determinism and reentrancy, and the fuzzers'
# regression inputs. The bad-scenario table itself lives in tests/cli.
if(TARGET flatquad::cvode)
  flatquad_add_test(test_hardening_closed_loop LABEL fast SOURCES test_closed_loop_failures.cpp
    LIBS flatquad::cvode)
endif()
