/// @file FclObstacles.h
/// @brief Obstacles as FCL geometry: triangle meshes (any format assimp reads), OctoMaps and
/// boxes, cylinders and spheres, tested against the body as an fcl::Ellipsoid.
#pragma once

#include "flatlattice/Obstacles.h"
#include "flatlattice/OccupancyGrid.h"

#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace flatlattice
{
    /// Where a loaded model goes: world = rotation * (scale * model) + translation.
    struct ModelPlacement
    {
        double scale = 1.0;                                      ///< uniform scale, > 0 (e.g. 0.01 for cm)
        Vec3 translation = Vec3::Zero();                         ///< metres
        Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< a rotation matrix
    };

    /// A triangle mesh in memory (vertices in metres, triangles as vertex indices).
    struct TriangleMesh
    {
        std::vector<Vec3> vertices;
        std::vector<std::array<unsigned int, 3>> triangles;
    };

    /// @brief Reads every triangle of a model file with assimp (.stl, .obj, .ply, .dae, ...),
    /// node transforms applied, then the placement.
    /// @throws std::runtime_error naming the file when it cannot be read or holds no triangles
    TriangleMesh loadTriangleMesh(const std::string &path, const ModelPlacement &placement = {});

    /// @brief FCL collision geometry.
    ///
    /// The body is an fcl::Ellipsoid with radii (r, r, h) at the pose (rotation with yaw 0: the
    /// body is symmetric about z_B, so yaw does not change the set). A mesh is a surface (FCL's
    /// BVH model): a body wholly inside a closed mesh does not touch it. An OctoMap's occupied
    /// leaves are boxes (fcl::OcTree with the map's occupancy threshold). collides() with
    /// margin > 0 also reports a body whose FCL distance to an object is <= margin.
    ///
    /// Build it, then share it as const: const queries are thread-safe (each builds its own
    /// query object; the geometry is read-only). Adding geometry is not thread-safe.
    class FclObstacles : public Obstacles
    {
    public:
        FclObstacles();
        ~FclObstacles() override;
        FclObstacles(const FclObstacles &) = delete;
        FclObstacles &operator=(const FclObstacles &) = delete;

        /// Axis-aligned box. @throws std::invalid_argument for a non-positive or non-finite size
        void addBox(const Vec3 &center, const Vec3 &size);
        /// Vertical cylinder (axis along world z) of the given height centred at `center`.
        void addCylinder(const Vec3 &center, double radius, double height);
        void addSphere(const Vec3 &center, double radius);
        /// @throws std::invalid_argument for an empty mesh or an index out of range
        void addMesh(const TriangleMesh &mesh);
        /// loadTriangleMesh(path, placement), then addMesh.
        void addMeshFile(const std::string &path, const ModelPlacement &placement = {});
        /// An OctoMap binary (.bt) or full (.ot) file. @throws std::runtime_error naming the file
        void addOctomapFile(const std::string &path);

        /// The occupied cells of a 3-D OccupancyGrid as an OctoMap of the grid's resolution (exact
        /// boxes). @throws std::invalid_argument for a 2-D grid, or an origin that is not a whole
        /// multiple of the resolution (OctoMap's cells are aligned with the world's origin)
        void addOccupancyGrid(const OccupancyGrid &grid);

        std::size_t objectCount() const;

        /// How far FCL's GJK distance may exceed the true one, metres. Measured: up to 3.7e-4 m for an
        /// ellipsoid against a sphere (tests/test_fcl_obstacles.cpp); distances are reduced by this
        /// much so that they stay lower bounds.
        static constexpr double kDistanceSlack = 1e-3;

        /// Margin 0: FCL's collision test. Margin > 0: also true when FCL's distance is within
        /// margin + kDistanceSlack (so a certified check never trusts GJK's overestimate).
        bool collides(const EllipsoidBody &body, const BodyPose &pose, double margin = 0.0) const override;
        /// Distance from q to the nearest object's bounding box (a lower bound).
        double clearanceBound(const Vec3 &q) const override;
        /// FCL's distance less kDistanceSlack (at least 0): a lower bound on the true distance.
        double distance(const EllipsoidBody &body, const BodyPose &pose) const override;
        bool hasExactDistance() const override { return false; }
        std::string describe() const override;

    private:
        struct Impl;
        std::unique_ptr<Impl> impl_;
    };
}  // namespace flatlattice
