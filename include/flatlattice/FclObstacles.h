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

    /// @brief Reads every triangle of a model file, node transforms applied, then the placement.
    ///
    /// PLY, STL and OFF (by the extension; PLY also by its first line, and a file of an extension
    /// assimp does not know by its content) are read here, with every count a header states
    /// checked against the file's size before anything is stored, so memory stays proportional to
    /// the file. Every other format is read by assimp (.obj, .dae, .gltf, .3ds, ...), no
    /// post-processing; the files a model names (an OBJ's mtllib, a glTF's buffers) are opened
    /// only when they are regular files, so a FIFO never blocks the load. Polygons become fans of
    /// triangles; degenerate triangles (see FclObstacles::addMesh) are dropped from the result.
    /// @throws std::runtime_error naming the file when it cannot be read, holds no triangles, or
    /// only degenerate ones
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
        /// Degenerate triangles are left out: those with |(b - a) x (c - a)| <= 1e-12 L^2, L the
        /// longest edge (a height over that edge of at most 1e-12 L: coincident or collinear
        /// vertices). They cover no surface, and FCL's GJK does not handle them robustly.
        /// @throws std::invalid_argument for an empty mesh, an index out of range, a vertex that is
        /// not finite, or a mesh whose triangles are all degenerate
        void addMesh(const TriangleMesh &mesh);
        /// loadTriangleMesh(path, placement), then addMesh.
        void addMeshFile(const std::string &path, const ModelPlacement &placement = {});
        /// An OctoMap binary (.bt) or full (.ot) file, told apart by its first line. The header
        /// and the whole tree are checked before OctoMap reads them: id OcTree, a resolution finite
        /// and > 0, a size equal to the nodes in the data, at most OctoMap's 16 levels, no byte
        /// missing, finite log-odds (.ot). While OctoMap reads, std::cerr is captured (its buffer
        /// swapped, restored on every path), so OctoMap prints nothing; do not write to std::cerr
        /// from another thread meanwhile.
        /// @throws std::runtime_error naming the file and what is wrong, with nothing printed
        void addOctomapFile(const std::string &path);

        /// The occupied cells of a 3-D OccupancyGrid as an OctoMap of the grid's resolution (exact
        /// boxes, each cell inserted by its integer key, so none is dropped or moved).
        /// @throws std::invalid_argument for a 2-D grid, an origin that is not a whole multiple of
        /// the resolution (OctoMap's cells are aligned with the world's origin), or a grid that
        /// reaches beyond the cells -32768..32767 around the origin that an OctoMap holds (3276.8 m
        /// at 0.1 m), naming the axis and the extent
        void addOccupancyGrid(const OccupancyGrid &grid);

        std::size_t objectCount() const;

        /// How far FCL's GJK distance may exceed the true one, metres; distances are reduced by this
        /// much so that they stay lower bounds. Distances use FCL's own GJK (GST_INDEP): for an
        /// ellipsoid against a ball, 20,000 random poses, it exceeded the exact gap by less than
        /// 1e-5 m (FclObstacles.DistanceOverestimatesByFarLessThanTheSlack; FCL's default libccd GJK
        /// exceeded it by 3.5e-3 m there, and aborts on an exact touch).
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
