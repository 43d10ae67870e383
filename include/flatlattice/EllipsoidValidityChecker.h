/// @file EllipsoidValidityChecker.h
/// @brief The include path `<flatlattice/EllipsoidValidityChecker.h>` of
/// flatlattice/collision/EllipsoidValidityChecker.h (the collision room).
#pragma once

#include "flatlattice/collision/EllipsoidValidityChecker.h"
