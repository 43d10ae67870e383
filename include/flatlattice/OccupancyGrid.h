/// @file OccupancyGrid.h
/// @brief The include path `<flatlattice/OccupancyGrid.h>` of flatlattice/collision/OccupancyGrid.h (the collision
/// room).
#pragma once

#include "flatlattice/collision/OccupancyGrid.h"
