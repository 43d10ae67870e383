/// @file FlatStatePropagator.h
/// @brief The include path `<flatlattice/FlatStatePropagator.h>` of flatlattice/ompl/FlatStatePropagator.h (the ompl
/// room).
#pragma once

#include "flatlattice/ompl/FlatStatePropagator.h"
