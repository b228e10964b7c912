// Counts global operator new calls in a test binary (allocation_counter.cpp replaces it).
#pragma once

namespace flatquad::testing {
/// Number of operator new calls so far in this process.
long allocation_count();
}  // namespace flatquad::testing
