/// @file Flatness.h
/// @brief The include path `<flatlattice/Flatness.h>` of flatlattice/core/Flatness.h (the core room).
#pragma once

#include "flatlattice/core/Flatness.h"
