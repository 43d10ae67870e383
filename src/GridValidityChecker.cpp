#include "flatlattice/GridValidityChecker.h"

#include "flatlattice/FlatStateSpace.h"

#include "SkipAhead.h"
#include "Validate.h"

#include <ompl/base/SpaceInformation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        /// Default spacing of checked positions, in cells.
        constexpr double kDefaultSpacingCells = 0.5;
        /// Certified check: pieces are halved down to this radius (m); a path closer than this to a
        /// blocked cell counts as touching it (finer grazes cost many halvings and matter to nobody).
        constexpr double kSmallestPiece = 1e-6;
        constexpr int kMaxHalvings = 60;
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
        certified_ = settings.certified;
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

    double GridValidityChecker::distanceWithin(const Vec3 &p, double r) const
    {
        const OccupancyGrid &g = *grid_;
        const unsigned int dim = g.dim();
        const double res = g.resolution();
        const Vec3 lo = g.origin(), hi = g.upper();
        double best = std::numeric_limits<double>::infinity();
        for (unsigned int a = 0; a < dim; ++a)
        {
            if (!(p[a] >= lo[a] && p[a] <= hi[a]))
                return 0.0;  // outside (or not finite)
            best = std::min({best, p[a] - lo[a], hi[a] - p[a]});
        }
        // the cells that meet the box [p - r, p + r]: at most 2 per axis while r is below a cell
        Eigen::Vector3i first = Eigen::Vector3i::Zero(), last = Eigen::Vector3i::Zero();
        for (unsigned int a = 0; a < dim; ++a)
        {
            first[a] = static_cast<int>(std::floor((p[a] - r - lo[a]) / res));
            last[a] = static_cast<int>(std::floor((p[a] + r - lo[a]) / res));
        }
        double best2 = best * best;
        for (int i = first[0]; i <= last[0]; ++i)
            for (int j = first[1]; j <= last[1]; ++j)
                for (int k = first[2]; k <= last[2]; ++k)
                {
                    const Vec3 cell(i, j, k);
                    Vec3 centre = lo + (cell.array() + 0.5).matrix() * res;
                    if (dim == 2)
                        centre.z() = 0.0;
                    if (!g.blocked(centre))
                        continue;
                    double d2 = 0.0;  // squared distance from p to the cell's closed box
                    for (unsigned int a = 0; a < dim; ++a)
                    {
                        const double c0 = lo[a] + cell[a] * res, c1 = c0 + res;
                        const double gap = std::max({c0 - p[a], 0.0, p[a] - c1});
                        d2 += gap * gap;
                    }
                    best2 = std::min(best2, d2);
                }
        return std::sqrt(best2);
    }

    bool GridValidityChecker::pieceFree(const Primitive &primitive, double t0, double t1, double speed, int depth) const
    {
        const double tm = 0.5 * (t0 + t1);
        const Vec3 pm = primitive.derivative(0, tm);
        const double r = 0.5 * speed * (t1 - t0);  // every point of the piece is this close to pm
        if (grid_->clearanceBound(pm) > r)
            return true;
        return pieceFreeNear(primitive, t0, t1, pm, r, speed, depth);
    }

    bool GridValidityChecker::pieceFreeNear(const Primitive &primitive, double t0, double t1, const Vec3 &pm, double r,
                                            double speed, int depth) const
    {
        const double tm = 0.5 * (t0 + t1);
        const double d = distanceWithin(pm, r);
        if (d > r)
            return true;
        // in or on a blocked cell, or grazing one closer than 1 um (rounding puts lattice paths
        // along cell faces a few 1e-16 m off them: those touch)
        if (d <= kSmallestPiece || r < kSmallestPiece || depth >= kMaxHalvings)
            return false;
        return pieceFree(primitive, t0, tm, speed, depth + 1) && pieceFree(primitive, tm, t1, speed, depth + 1);
    }

    bool GridValidityChecker::isPrimitiveValid(const Primitive &primitive) const
    {
        const double T = primitive.duration();
        const double speed = primitive.order() == 1 ? primitive.input().norm() : primitive.maxNorm(1);
        const unsigned int n = std::max(1u, static_cast<unsigned int>(std::ceil(speed * T / spacing_)));
        const double step = speed * T / n;
        if (certified_)
        {
            if (!(speed > 0.0))
                return speed == 0.0 && !grid_->blocked(primitive.derivative(0, 0.0));
            for (unsigned int i = 0; i < n;)
            {
                const double t0 = T * i / n, t1 = T * (i + 1) / n;
                const Vec3 pm = primitive.derivative(0, 0.5 * (t0 + t1));
                const double clear = grid_->clearanceBound(pm) - 0.5 * step;
                if (clear > 0.0)
                {
                    // piece j's points lie within (j - i) step + step / 2 of pm: free while that is
                    // below the bound
                    i += detail::instantsToAdvance(clear, step, n);
                    continue;
                }
                // the bound at pm did not clear the piece: straight to the exact distance
                if (!pieceFreeNear(primitive, t0, t1, pm, 0.5 * step, speed, 0))
                    return false;
                ++i;
            }
            return true;
        }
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
