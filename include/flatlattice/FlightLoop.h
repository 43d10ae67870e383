/// @file FlightLoop.h
/// @brief The include path `<flatlattice/FlightLoop.h>` of flatlattice/flight/FlightLoop.h (the flight room).
#pragma once

#include "flatlattice/flight/FlightLoop.h"
