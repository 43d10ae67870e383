/// @file Lqmt.h
/// @brief The include path `<flatlattice/Lqmt.h>` of flatlattice/core/Lqmt.h (the core room).
#pragma once

#include "flatlattice/core/Lqmt.h"
