/// @file Polynomial.h
/// @brief The include path `<flatlattice/Polynomial.h>` of flatlattice/core/Polynomial.h (the core room).
#pragma once

#include "flatlattice/core/Polynomial.h"
