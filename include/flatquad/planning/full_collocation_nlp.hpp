// Deprecated forwarding header, kept for one release: FullCollocationNlp lives in
// flatquad/planning/full_collocation/full_collocation_nlp.hpp (docs/architecture.md, "Moved
// headers").
#pragma once

#include "flatquad/planning/full_collocation/full_collocation_nlp.hpp"
