#include "flatlattice/GridValidityChecker.h"

#include "flatlattice/FlatStateSpace.h"

#include "SkipAhead.h"
#include "Validate.h"

#include <ompl/base/SpaceInformation.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        /// Default spacing of checked positions, in cells.
        constexpr double kDefaultSpacingCells = 0.5;
    }  // namespace

    GridValidityChecker::GridValidityChecker(const ompl::base::SpaceInformationPtr &si,
                                             std::shared_ptr<const OccupancyGrid> grid,
                                             const GridCheckSettings &settings)
      : ompl::base::StateValidityChecker(si), grid_(std::move(grid))
    {
        if (!grid_)
            throw std::invalid_argument("flatlattice: GridValidityChecker needs a grid (got null)");
        detail::requireNonNegative("GridCheckSettings::spacing", settings.spacing);
        const unsigned int dim = flatDimensionOf(si->getStateSpace().get());
        if (dim != grid_->dim())
            throw std::invalid_argument(
                "flatlattice: GridValidityChecker needs a state space of the grid's dimension " +
                std::to_string(grid_->dim()) + " (got '" + si->getStateSpace()->getName() + "', spatial dimension " +
                std::to_string(dim) + ")");
        spacing_ = settings.spacing > 0.0 ? settings.spacing : kDefaultSpacingCells * grid_->resolution();
        specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::BOUNDED_APPROXIMATE;
    }

    bool GridValidityChecker::isValid(const ompl::base::State *state) const
    {
        if (!si_->satisfiesBounds(state))
            return false;
        const Vec3 p = readFlatState(si_->getStateSpace().get(), state).p();
        return p.allFinite() && !grid_->blocked(p);
    }

    double GridValidityChecker::clearance(const ompl::base::State *state) const
    {
        return grid_->clearanceBound(readFlatState(si_->getStateSpace().get(), state).p());
    }

    bool GridValidityChecker::isPrimitiveValid(const Primitive &primitive) const
    {
        const double T = primitive.duration();
        const double speed = primitive.order() == 1 ? primitive.input().norm() : primitive.maxNorm(1);
        const unsigned int n = std::max(1u, static_cast<unsigned int>(std::ceil(speed * T / spacing_)));
        const double step = speed * T / n;
        for (unsigned int i = 0; i <= n;)
        {
            const Vec3 p = primitive.derivative(0, T * i / n);
            const double clear = grid_->clearanceBound(p);
            if (clear <= 0.0)
            {
                // blocked, or a free cell that touches an occupied one
                if (grid_->blocked(p))
                    return false;
                ++i;
                continue;
            }
            if (step <= 0.0)
                break;
            i += detail::instantsToAdvance(clear, step, n);  // later instants nearer than clear are free too
        }
        return true;
    }
}  // namespace flatlattice
