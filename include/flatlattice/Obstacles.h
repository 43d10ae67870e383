/// @file Obstacles.h
/// @brief The include path `<flatlattice/Obstacles.h>` of flatlattice/collision/Obstacles.h (the collision room).
#pragma once

#include "flatlattice/collision/Obstacles.h"
