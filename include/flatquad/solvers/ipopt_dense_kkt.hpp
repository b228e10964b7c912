// Deprecated forwarding header, kept for one release: Ipopt's dense KKT solver (an internal) lives
// in flatquad/solvers/detail/ipopt_dense_kkt.hpp (docs/architecture.md, "Moved headers").
#pragma once

#include "flatquad/solvers/detail/ipopt_dense_kkt.hpp"
