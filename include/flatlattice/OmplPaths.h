/// @file OmplPaths.h
/// @brief The include path `<flatlattice/OmplPaths.h>` of flatlattice/ompl/OmplPaths.h (the ompl room).
#pragma once

#include "flatlattice/ompl/OmplPaths.h"
