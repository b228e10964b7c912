// A count of C++ heap allocations (global operator new), for "evaluations do not allocate" tests.
// Link allocation_counter.cpp into the test executable.
#pragma once

namespace flatquad::testing {

/// Number of calls to the global operator new / new[] since the program started.
long heap_allocations();

}  // namespace flatquad::testing
