/// @file PointCloudObstacles.h
/// @brief The include path `<flatlattice/PointCloudObstacles.h>` of flatlattice/collision/PointCloudObstacles.h (the
/// collision room).
#pragma once

#include "flatlattice/collision/PointCloudObstacles.h"
