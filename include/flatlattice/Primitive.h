/// @file Primitive.h
/// @brief The include path `<flatlattice/Primitive.h>` of flatlattice/core/Primitive.h (the core room).
#pragma once

#include "flatlattice/core/Primitive.h"
