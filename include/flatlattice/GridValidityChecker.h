/// @file GridValidityChecker.h
/// @brief The include path `<flatlattice/GridValidityChecker.h>` of flatlattice/collision/GridValidityChecker.h (the
/// collision room).
#pragma once

#include "flatlattice/collision/GridValidityChecker.h"
