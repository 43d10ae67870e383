/// @file PrimitiveValidityChecker.h
/// @brief The include path `<flatlattice/PrimitiveValidityChecker.h>` of flatlattice/core/PrimitiveValidityChecker.h
/// (the core room).
#pragma once

#include "flatlattice/core/PrimitiveValidityChecker.h"
