// Deprecated forwarding header, kept for one release: the automatic differentiation (an internal)
// lives in flatquad/detail/autodiff/dual1.hpp (docs/architecture.md, "Moved headers").
#pragma once

#include "flatquad/detail/autodiff/dual1.hpp"
