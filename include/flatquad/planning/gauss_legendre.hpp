// Deprecated forwarding header, kept for one release: Gauss-Legendre quadrature (an internal) lives
// in flatquad/planning/detail/gauss_legendre.hpp (docs/architecture.md, "Moved headers").
#pragma once

#include "flatquad/planning/detail/gauss_legendre.hpp"
