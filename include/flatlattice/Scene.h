/// @file Scene.h
/// @brief The include path `<flatlattice/Scene.h>` of flatlattice/io/Scene.h (the io room).
#pragma once

#include "flatlattice/io/Scene.h"
