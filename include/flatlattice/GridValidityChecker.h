/// @file GridValidityChecker.h
/// @brief A point robot in an occupancy grid (the authors' map planner's model: the map is
/// inflated by the robot's size beforehand), as an OMPL StateValidityChecker that also checks
/// whole primitives.
#pragma once

#include "flatlattice/OccupancyGrid.h"
#include "flatlattice/PrimitiveValidityChecker.h"

#include <ompl/base/StateValidityChecker.h>

#include <memory>

namespace flatlattice
{
    /// Settings of GridValidityChecker.
    struct GridCheckSettings
    {
        /// Largest path length between checked positions along a primitive, metres; 0 means half
        /// a cell (default 0).
        double spacing = 0.0;
    };

    /// @brief Validity of positions and primitives in an OccupancyGrid.
    ///
    /// isValid(state): inside the space's bounds and in a free cell. isPrimitiveValid(p): every
    /// instant t_i = i T / n, n = ceil(L / spacing) with L = max speed * T, is in a free cell
    /// (sampled, as the authors' planner does: a corner of a cell narrower than the spacing can be
    /// cut). Where the grid's distance bound at a checked instant exceeds the path to the next
    /// ones, those are known free without a look-up (the bound is 1-Lipschitz, the path is at
    /// most speed * dt per instant). The answers equal checking every instant.
    ///
    /// The grid is shared and const: queries are thread-safe.
    class GridValidityChecker : public ompl::base::StateValidityChecker, public PrimitiveValidityChecker
    {
    public:
        /// @throws std::invalid_argument for a null grid, a spacing < 0, or a space that is not a
        /// FlatStateSpace or 2-D/3-D RealVectorStateSpace of the grid's dimension
        GridValidityChecker(const ompl::base::SpaceInformationPtr &si, std::shared_ptr<const OccupancyGrid> grid,
                            const GridCheckSettings &settings = {});

        bool isValid(const ompl::base::State *state) const override;
        /// The grid's clearance bound at the state's position (a lower bound on the distance).
        double clearance(const ompl::base::State *state) const override;
        bool isPrimitiveValid(const Primitive &primitive) const override;

        const OccupancyGrid &grid() const { return *grid_; }
        double spacing() const { return spacing_; }

    private:
        std::shared_ptr<const OccupancyGrid> grid_;
        double spacing_;
    };
}  // namespace flatlattice
