/// @file Body.h
/// @brief The include path `<flatlattice/Body.h>` of flatlattice/collision/Body.h (the collision room).
#pragma once

#include "flatlattice/collision/Body.h"
