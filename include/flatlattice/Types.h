/// @file Types.h
/// @brief The include path `<flatlattice/Types.h>` of flatlattice/core/Types.h (the core room).
#pragma once

#include "flatlattice/core/Types.h"
