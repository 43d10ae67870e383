/// @file ControlSet.h
/// @brief The include path `<flatlattice/ControlSet.h>` of flatlattice/core/ControlSet.h (the core room).
#pragma once

#include "flatlattice/core/ControlSet.h"
