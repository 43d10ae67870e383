/// @file Trajectory.h
/// @brief The include path `<flatlattice/Trajectory.h>` of flatlattice/core/Trajectory.h (the core room).
#pragma once

#include "flatlattice/core/Trajectory.h"
