/// @file LatticePlanner.h
/// @brief The include path `<flatlattice/LatticePlanner.h>` of flatlattice/planner/LatticePlanner.h (the planner room).
#pragma once

#include "flatlattice/planner/LatticePlanner.h"
