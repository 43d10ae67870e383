/// @file LatticePlannerSettings.h
/// @brief The include path `<flatlattice/LatticePlannerSettings.h>` of flatlattice/planner/LatticePlannerSettings.h
/// (the planner room).
#pragma once

#include "flatlattice/planner/LatticePlannerSettings.h"
