/// @file FclObstacles.h
/// @brief Obstacles as FCL geometry: triangle meshes (any format assimp reads), OctoMaps and
/// boxes, cylinders and spheres, tested against the body as an fcl::Ellipsoid.
#pragma once

#include "flatlattice/collision/Obstacles.h"
#include "flatlattice/collision/OccupancyGrid.h"

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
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
    /// PLY, STL, OFF and OBJ (by the extension; PLY also by its first line, and a file of an
    /// extension assimp does not know by its content) are read here, with every count a header
    /// states checked against the file's size before anything is stored, so memory stays
    /// proportional to the file; an OBJ's geometry only (its materials are not opened; free-form
    /// geometry is refused). Every other format is read by assimp (.dae, .gltf, .3ds, ...), no
    /// post-processing; the files a model names (a glTF's buffers) are opened only when they are
    /// regular files, so a FIFO never blocks the load. Polygons become fans of
    /// triangles; degenerate triangles (see FclObstacles::addMesh) are dropped from the result.
    /// @throws std::runtime_error naming the file when it cannot be read, holds no triangles, only
    /// degenerate ones, or a placed vertex that is not finite or lies beyond
    /// FclObstacles::kMaxCoordinate
    TriangleMesh loadTriangleMesh(const std::string &path, const ModelPlacement &placement = {});

    /// An occupied cube of an OctoMap or of a 3-D occupancy grid, axis-aligned.
    struct OccupiedCell
    {
        Vec3 centre = Vec3::Zero();  ///< metres
        double edge = 0.0;           ///< metres
    };

    /// The occupied leaves of an OctoMap as cubes, and the map's resolution (its finest edge).
    struct OctomapCells
    {
        double resolution = 0.0;
        std::vector<OccupiedCell> cells;
    };

    /// Settings of FclObstacles (each with its unit and default).
    struct FclSettings
    {
        /// Boxes, spheres, cylinders and meshes answered by flatlattice's own certified tests
        /// (separating directions of the shapes' features; a mesh's distance field and triangle
        /// buckets), FCL only for the queries they leave unsettled; false sends every query to FCL
        /// (default true). Answers are the same either way but within FCL's GJK tolerance of a
        /// threshold.
        bool analytic = true;
        /// Edge of a mesh's distance-field voxels, metres (default 0.1); coarsened to fit
        /// maxMeshFieldVoxels.
        double meshFieldResolution = 0.1;
        /// Margin around a mesh's bounding box covered by its field, metres (default 0.5); beyond
        /// the field the bound is the distance to the mesh's bounding box.
        double meshFieldPadding = 0.5;
        /// Most voxels of one mesh's field (default 2^23: 4 bytes each kept, 8 more while building,
        /// plus 4 per triangle entry of its buckets); a mesh's field has at most
        /// FclObstacles::meshFieldVoxelBudget(triangles) voxels as well.
        std::size_t maxMeshFieldVoxels = std::size_t{1} << 23;
    };

    /// @brief FCL collision geometry.
    ///
    /// The body is an fcl::Ellipsoid with radii (r, r, h) at the pose (rotation with yaw 0: the
    /// body is symmetric about z_B, so yaw does not change the set). A mesh is a surface (FCL's
    /// BVH model): a body wholly inside a closed mesh does not touch it. An OctoMap's occupied
    /// leaves are boxes (fcl::OcTree with the map's occupancy threshold). collides() with
    /// margin > 0 also reports a body whose FCL distance to an object is <= margin.
    ///
    /// With FclSettings::analytic (the default), boxes, spheres, cylinders and meshes are first
    /// asked of closed-form tests that prove either answer or leave the query unsettled, and only
    /// unsettled queries reach FCL (doc/collision.md, "Shapes and meshes without FCL"): the
    /// body's distance to a box, a sphere or a cylinder's side or end is computed from the
    /// shape's features; a mesh has a distance field (a lower bound on the distance to its
    /// triangles per voxel) and per-voxel triangle lists, and the body is tested against each
    /// triangle near it. They never answer "free" for a body within the margin of an object.
    ///
    /// Build it, then share it as const: const queries are thread-safe (each builds its own
    /// query object; the geometry is read-only). Adding geometry is not thread-safe.
    class FclObstacles : public Obstacles
    {
    public:
        FclObstacles();
        /// @throws std::invalid_argument for a mesh field resolution not finite and > 0, a
        /// negative or non-finite padding, or a voxel budget below 1
        explicit FclObstacles(const FclSettings &settings);
        /// The most voxels of the distance field of a mesh of this many triangles:
        /// max(2^20, 1,024 per triangle) (a small mesh spread far apart gets a coarser field, not
        /// seconds of building).
        static std::size_t meshFieldVoxelBudget(std::size_t triangles);
        /// Every coordinate of the geometry is at most this far from the world's origin, metres
        /// (1,000 km): a box's or a cylinder's corners, a sphere's extreme points, a mesh's
        /// vertices, an OctoMap's cells. FCL's GJK and MPR iterations need not end for geometry
        /// near 1e30 m, so such input is refused rather than queried.
        static constexpr double kMaxCoordinate = 1e6;
        ~FclObstacles() override;
        FclObstacles(const FclObstacles &) = delete;
        FclObstacles &operator=(const FclObstacles &) = delete;

        /// Axis-aligned box. @throws std::invalid_argument for a non-positive or non-finite size, a
        /// centre that is not finite, or a corner beyond kMaxCoordinate
        void addBox(const Vec3 &center, const Vec3 &size);
        /// Vertical cylinder (axis along world z) of the given height centred at `center`.
        /// @throws std::invalid_argument as addBox does
        void addCylinder(const Vec3 &center, double radius, double height);
        /// @throws std::invalid_argument as addBox does
        void addSphere(const Vec3 &center, double radius);
        /// Degenerate triangles are left out: those with |(b - a) x (c - a)| <= 1e-12 L^2, L the
        /// longest edge (a height over that edge of at most 1e-12 L: coincident or collinear
        /// vertices). They cover no surface, and FCL's GJK does not handle them robustly.
        /// @throws std::invalid_argument for an empty mesh, an index out of range, a vertex that is
        /// not finite or beyond kMaxCoordinate, or a mesh whose triangles are all degenerate
        void addMesh(const TriangleMesh &mesh);
        /// loadTriangleMesh(path, placement), then addMesh.
        void addMeshFile(const std::string &path, const ModelPlacement &placement = {});
        /// An OctoMap binary (.bt) or full (.ot) file, told apart by its first line. The header
        /// and the whole tree are checked before OctoMap reads them: id OcTree, a resolution finite,
        /// > 0 and at most kMaxCoordinate / 32768 (so that every cell lies within kMaxCoordinate), a size equal to the
        /// nodes in the data, at most OctoMap's 16 levels, no byte missing, finite log-odds (.ot). While OctoMap reads,
        /// std::cerr is captured (its buffer swapped, restored on every path), so OctoMap prints nothing; do not write
        /// to std::cerr from another thread meanwhile.
        /// Returns the map's occupied leaves as readOctomapCells gives them.
        /// @throws std::runtime_error naming the file and what is wrong, with nothing printed
        OctomapCells addOctomapFile(const std::string &path);

        /// @brief The occupied leaves of an OctoMap file, read and checked as addOctomapFile reads
        /// it, each as its cube: the leaves the fcl::OcTree of addOctomapFile collides with, those
        /// at or above the map's occupancy threshold with a log-odds above 0 (FCL takes a log-odds
        /// of 0 or less as free).
        /// @throws std::runtime_error as addOctomapFile does
        static OctomapCells readOctomapCells(const std::string &path);
        /// @brief Cubes of the OctoMap grid of `resolution` (cell k of an axis spans [k res, (k + 1)
        /// res), k in -32768..32767) as one OctoMap, e.g. some of readOctomapCells' leaves or the
        /// occupied cells of a 3-D occupancy grid whose origin is a whole multiple of its
        /// resolution: the OctoMap holding every grid cell of every cube, so a body collides with it
        /// exactly when it collides with one of the cubes as a box. Nothing is added for no cubes.
        /// @throws std::invalid_argument for a resolution not finite, > 0 and at most
        /// kMaxCoordinate / 32768, or a cube whose edge is not resolution x 2^k (k in 0..16), whose
        /// corner is not on the grid or that reaches beyond its cells, naming the cube; or for cubes
        /// of more than kMaxOctomapGridCells grid cells in all
        void addOctomapCells(const std::vector<OccupiedCell> &cells, double resolution);
        /// Throws what addOctomapCells would throw for these cubes, adding nothing.
        static void checkOctomapCells(const std::vector<OccupiedCell> &cells, double resolution);
        /// The most grid cells addOctomapCells builds at once (2^24).
        static constexpr unsigned long long kMaxOctomapGridCells = 1ULL << 24;

        /// The occupied cells of a 3-D OccupancyGrid as an OctoMap of the grid's resolution (exact
        /// boxes, each cell inserted by its integer key, so none is dropped or moved).
        /// @throws std::invalid_argument for a 2-D grid, a resolution above kMaxCoordinate / 32768
        /// (as for OctoMap files), an origin that is not a whole multiple of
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

        /// Margin 0: whether the body touches an object. Margin > 0: whether an object lies within
        /// margin + kDistanceSlack of the body (the slack keeps FCL's answers, whose distances may
        /// exceed the truth, conservative; the closed-form tests apply the same threshold, so both
        /// give one answer). Objects a closed-form test cannot settle go to FCL: its collision
        /// test, and for margin > 0 its distance within margin + kDistanceSlack.
        bool collides(const EllipsoidBody &body, const BodyPose &pose, double margin = 0.0) const override;
        /// A lower bound on the distance from q to the nearest object: the exact distance to a
        /// sphere or a cylinder and to an axis-aligned box, a mesh's distance field (analytic),
        /// the distance to the object's bounding box otherwise (each less a rounding allowance).
        /// From 4 objects on, the first call after geometry is added builds a grid over the
        /// objects whose cells list the objects that can be nearest there; the answer is the
        /// minimum over every object's bound, bit for bit, in time that grows with the objects
        /// near q rather than with all of them.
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
