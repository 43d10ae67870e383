/// @file PointCloudIO.h
/// @brief Reading point clouds: PLY (ascii, binary little and big endian), PCD (ascii, binary)
/// and plain text (.xyz, .txt: x y z per line).
#pragma once

#include "flatlattice/core/Types.h"

#include <string>
#include <vector>

namespace flatlattice
{
    /// @brief The x, y, z of every point in the file, in file order; other properties are skipped.
    ///
    /// The format comes from the extension (.ply, .pcd, .xyz, .txt; case-insensitive). Values are
    /// returned as read: non-finite points are kept (PointCloudObstacles rejects them by index).
    /// @throws std::runtime_error naming the file and what is wrong (unknown extension, malformed
    /// header, missing x/y/z, unsupported type or encoding such as PCD binary_compressed,
    /// truncated data, a bad number on a given line)
    std::vector<Vec3> readPointCloud(const std::string &path);

    /// Writes a binary little-endian PLY of float32 x, y, z (for tests and tools).
    /// @throws std::runtime_error when the file cannot be written
    void writePointCloudPly(const std::string &path, const std::vector<Vec3> &points);
}  // namespace flatlattice
