/// @file FclObstacles.h
/// @brief The include path `<flatlattice/FclObstacles.h>` of flatlattice/collision/FclObstacles.h (the collision room).
#pragma once

#include "flatlattice/collision/FclObstacles.h"
