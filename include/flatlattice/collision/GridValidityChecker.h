/// @file GridValidityChecker.h
/// @brief A point robot in an occupancy grid (the authors' map planner's model: the map is
/// inflated by the robot's size beforehand), as an OMPL StateValidityChecker that also checks
/// whole primitives.
#pragma once

#include "flatlattice/collision/OccupancyGrid.h"
#include "flatlattice/core/PrimitiveValidityChecker.h"

#include <ompl/base/StateValidityChecker.h>

#include <memory>
#include <optional>

namespace flatlattice
{
    /// Settings of GridValidityChecker.
    struct GridCheckSettings
    {
        /// Largest path length between checked positions along a primitive, metres; 0 means half
        /// a cell (default 0).
        double spacing = 0.0;
        /// Certified (default): no instant of the primitive is in a blocked cell. Sampled: only the
        /// checked instants are (the authors' check; a cell corner between two of them can be cut).
        bool certified = true;
        /// Certified mode: remember which cells a primitive meets, per shape (its derivatives,
        /// input and duration) and start position within its cell, so that the primitives of a
        /// lattice, which repeat those, are checked by looking their cells up (default true).
        bool footprintCache = true;
    };

    /// @brief Validity of positions and primitives in an OccupancyGrid.
    ///
    /// isValid(state): inside the space's bounds and in a free cell. isPrimitiveValid(p), with
    /// n = ceil(L / spacing) pieces of [0, T], L = max speed * T:
    /// - certified (default): on each piece, every point is within r = L / (2 n) of the piece's
    ///   middle (along the path, so also in space); the piece is free when the middle is farther
    ///   than r + 1 um from every blocked cell and from the grid's outside (the grid's distance
    ///   bound, else the exact distance to the few cells that near), is in contact when the middle is in
    ///   or on a blocked cell (cells count as closed here: a path along the face of a blocked
    ///   cell touches it), and is halved otherwise, down to 1e-6 m: a path closer than 1 um to a
    ///   blocked cell counts as touching it. So no instant of a valid primitive is in a blocked cell; a bound that
    ///   clears several pieces at once skips them.
    /// - certified, with the footprint cache (default): the second time a primitive of the same
    ///   shape starts at the same place within a cell (both to 1e-9 m of displacement over the
    ///   primitive), its footprint is computed: the cells within 1 um (plus the 1e-8 m of the key's
    ///   rounding) of the path along every axis, found exactly from the times at which the path
    ///   crosses a cell face (polynomial roots) and its extrema. From then on such primitives are
    ///   free when their start cell's clearance exceeds the footprint's reach, and otherwise when no
    ///   footprint cell is occupied or outside the grid. The answer is the uncached check's, but
    ///   for paths that pass between 1 and 2 um from a blocked cell (either answer is within the
    ///   1 um tolerance). Up to 65,536 footprints are kept; beyond that, and for a shape seen once,
    ///   the uncached check runs.
    /// - sampled: the instants t_i = i T / n are in free cells (the authors' check: a corner of a
    ///   cell between two instants can be cut); where the grid's distance bound at an instant
    ///   exceeds the path to the next ones, those are known free without a look-up.
    ///
    /// The grid is shared and const, and the footprint cache is guarded by a reader-writer lock:
    /// queries are thread-safe.
    class GridValidityChecker : public ompl::base::StateValidityChecker, public PrimitiveValidityChecker
    {
    public:
        /// A point or a ball: no verdict depends on the yaw.
        bool dependsOnYaw() const override { return false; }
        /// @throws std::invalid_argument for a null grid, a spacing < 0, or a space that is not a
        /// FlatStateSpace or 2-D/3-D RealVectorStateSpace of the grid's dimension
        GridValidityChecker(const ompl::base::SpaceInformationPtr &si, std::shared_ptr<const OccupancyGrid> grid,
                            const GridCheckSettings &settings = {});
        ~GridValidityChecker() override;
        GridValidityChecker(const GridValidityChecker &) = delete;
        GridValidityChecker &operator=(const GridValidityChecker &) = delete;

        bool isValid(const ompl::base::State *state) const override;
        /// The grid's clearance bound at the state's position (a lower bound on the distance).
        double clearance(const ompl::base::State *state) const override;
        bool isPrimitiveValid(const Primitive &primitive) const override;
        /// The primitive's footprint (computed now when it is not cached yet), or null without the
        /// footprint cache or when the primitive cannot be keyed (outside the grid, huge terms).
        /// Its answers are cachedCheck's for the primitive moved to starts with the same place in
        /// their cells (to the key's rounding); elsewhere isTranslatedValid() returns nothing.
        ShapeToken shapeToken(const Primitive &primitive) const override;
        std::optional<bool> isTranslatedValid(ShapeToken token, const Vec3 &start) const override;

        const OccupancyGrid &grid() const { return *grid_; }
        double spacing() const { return spacing_; }
        /// Footprints computed so far (0 without the cache).
        std::size_t footprintCount() const;

    private:
        struct FootprintCache;
        struct Footprint;
        /// The certified answer through the footprint cache, or nothing when it has none (yet).
        std::optional<bool> cachedCheck(const Primitive &primitive) const;
        /// Where a primitive starts: its cell, its place in the cell (m per axis), the cell's
        /// linear index; false outside the grid or not finite.
        struct Start
        {
            Eigen::Vector3i cell = Eigen::Vector3i::Zero();
            Vec3 place = Vec3::Zero();
            std::size_t base = 0;
        };
        bool locate(const Vec3 &p0, Start &start) const;
        /// The footprint's cells are free when it starts at `start` (and inside the grid).
        bool footprintFree(const Footprint &footprint, const Start &start) const;

        bool pieceFree(const Primitive &primitive, double t0, double t1, double speed, int depth) const;
        /// pieceFree once the grid's bound at the middle pm (radius r) has not cleared the piece.
        bool pieceFreeNear(const Primitive &primitive, double t0, double t1, const Vec3 &pm, double r, double speed,
                           int depth) const;
        /// The exact distance from p to the closed blocked cells and the grid's outside when it is
        /// at most r (0 on a cell's face); some value above r otherwise.
        double distanceWithin(const Vec3 &p, double r) const;

        std::shared_ptr<const OccupancyGrid> grid_;
        double spacing_;
        bool certified_;
        std::unique_ptr<FootprintCache> cache_;  ///< null without GridCheckSettings::footprintCache
    };
}  // namespace flatlattice
