/// @file TrajectoryIO.h
/// @brief The include path `<flatlattice/TrajectoryIO.h>` of flatlattice/io/TrajectoryIO.h (the io room).
#pragma once

#include "flatlattice/io/TrajectoryIO.h"
