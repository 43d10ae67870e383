/// @file FlatGoal.h
/// @brief The include path `<flatlattice/FlatGoal.h>` of flatlattice/ompl/FlatGoal.h (the ompl room).
#pragma once

#include "flatlattice/ompl/FlatGoal.h"
