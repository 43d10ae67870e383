/// @file PointCloudObstacles.h
/// @brief Obstacles given as points: a nanoflann KD-tree for the exact test (as in Liu et al.,
/// RA-L 2018) behind a Euclidean distance field that answers most queries in one look-up.
#pragma once

#include "flatlattice/collision/Obstacles.h"

#include <cstddef>
#include <memory>
#include <vector>

namespace flatlattice
{
    /// Settings of PointCloudObstacles (each with its unit and default).
    struct PointCloudSettings
    {
        /// Edge of the distance field's cubic voxels, metres; 0 builds no field, so every query
        /// goes to the KD-tree (the paper's method). Default 0.1.
        double distanceFieldResolution = 0.1;
        /// Margin added around the cloud's bounding box by the field, metres (default 1).
        double distanceFieldPadding = 1.0;
        /// Most voxels the field may have; a finer field is coarsened to fit, with a log line
        /// (default 2^26; building takes 16 bytes per voxel, the field keeps 4).
        std::size_t maxDistanceFieldVoxels = std::size_t{1} << 26;
        /// Most voxels per point of the cloud: the field never has more than
        /// max(2^20, distanceFieldVoxelsPerPoint x points) voxels (nor maxDistanceFieldVoxels), so
        /// a few points spread over kilometres cost megabytes, not a gigabyte (default 64).
        std::size_t distanceFieldVoxelsPerPoint = 64;
        /// With a field: the exact test visits the points of the field's voxels that the body's
        /// bounding box overlaps (points sorted by voxel); false uses the KD-tree radius search
        /// as the paper does. Same answers either way (default true).
        bool voxelBuckets = true;
    };

    /// @brief A static point cloud (3-D points, metres).
    ///
    /// collides(): a point q is an obstacle of the body when q lies within `margin` of the
    /// ellipsoid (EllipsoidBody::near). The candidates, each tested exactly until the first hit, are
    /// the points in the voxels that the body's bounding box (grown by the margin) overlaps
    /// (PointCloudSettings::voxelBuckets, with a field), or the points the KD-tree finds within
    /// reach + margin of the centre.
    ///
    /// The distance field (optional, on by default) holds, per voxel c, the exact Euclidean distance
    /// between the box of c and the nearest box of a voxel that contains a point: the gap
    /// sqrt(sum_i max(0, |c_i - c'_i| - 1)^2) res, computed as a separable transform (per axis, a
    /// one-voxel min-dilation, then the squared distance transform of Felzenszwalb and Huttenlocher
    /// 2012). Every q in voxel c and every cloud point x in voxel c' are at least that far apart,
    /// so clearanceBound(q) never exceeds the true distance (stored rounded down to a float);
    /// outside the field the bound is the distance to the cloud's bounding box. A
    /// query whose bound exceeds reach + margin is free without touching the tree; every other one
    /// gets the exact test, so answers equal the brute force over all points.
    ///
    /// Immutable after construction: every const query is thread-safe. Not copyable.
    class PointCloudObstacles : public Obstacles
    {
    public:
        /// @throws std::invalid_argument when a point is not finite (naming its index) or a
        /// setting is out of range. An empty cloud is allowed: everything is free (logged).
        explicit PointCloudObstacles(std::vector<Vec3> points, const PointCloudSettings &settings = {});
        ~PointCloudObstacles() override;
        PointCloudObstacles(const PointCloudObstacles &) = delete;
        PointCloudObstacles &operator=(const PointCloudObstacles &) = delete;

        const std::vector<Vec3> &points() const { return points_; }
        std::size_t size() const { return points_.size(); }
        /// Resolution actually used by the distance field (0 when there is none).
        double distanceFieldResolution() const;
        /// Voxels of the distance field (0 when there is none).
        std::size_t distanceFieldVoxels() const;

        bool collides(const EllipsoidBody &body, const BodyPose &pose, double margin = 0.0) const override;
        /// The distance field's bound, or (without a field) the exact nearest-point distance.
        double clearanceBound(const Vec3 &q) const override;
        /// Exact distance from the body to the nearest point.
        double distance(const EllipsoidBody &body, const BodyPose &pose) const override;
        std::string describe() const override;

    private:
        struct Impl;
        std::vector<Vec3> points_;
        std::unique_ptr<Impl> impl_;
    };
}  // namespace flatlattice
