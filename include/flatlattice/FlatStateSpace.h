/// @file FlatStateSpace.h
/// @brief The include path `<flatlattice/FlatStateSpace.h>` of flatlattice/ompl/FlatStateSpace.h (the ompl room).
#pragma once

#include "flatlattice/ompl/FlatStateSpace.h"
