/// @file PointCloudIO.h
/// @brief The include path `<flatlattice/PointCloudIO.h>` of flatlattice/io/PointCloudIO.h (the io room).
#pragma once

#include "flatlattice/io/PointCloudIO.h"
