/// @file FlightLimits.h
/// @brief The include path `<flatlattice/FlightLimits.h>` of flatlattice/core/FlightLimits.h (the core room).
#pragma once

#include "flatlattice/core/FlightLimits.h"
