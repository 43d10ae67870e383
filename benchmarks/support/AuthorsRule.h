/// @file AuthorsRule.h
/// @brief A replica of the authors' acceptance rule for primitives, the reference for costs.
#pragma once

#include <flatlattice/collision/Body.h>
#include <flatlattice/collision/Obstacles.h>
#include <flatlattice/core/PrimitiveValidityChecker.h>
#include <flatlattice/ompl/FlatStateSpace.h>

#include <ompl/base/StateValidityChecker.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace flatlattice::bench
{
    /// @brief A replica of the authors' acceptance rule for a primitive (DecompUtil::isFree in their
    /// motion_primitive_library, read there; nothing of it is copied), to measure the least cost their
    /// search can return on a lattice: the optimum under this rule.
    ///
    /// The position bounds are tested at t = 0, T/2 and T only, with 1e-3 m of slack; the body at
    /// the N + 1 instants i T / N, N = ceil(v T / r) with v the largest per-axis speed over the
    /// primitive, each pose tested exactly against the cloud (their KD-tree radius search followed
    /// by the point-in-ellipsoid test gives the same answer; our test counts the body's surface in,
    /// theirs only its interior). The planner's own bounds must be
    /// wider than the real ones for this rule to be the one that applies.
    class AuthorsRuleChecker : public ompl::base::StateValidityChecker, public PrimitiveValidityChecker
    {
    public:
        AuthorsRuleChecker(const ompl::base::SpaceInformationPtr &si, EllipsoidBody body, ObstaclesPtr obstacles,
                           Vec3 low, Vec3 high)
          : ompl::base::StateValidityChecker(si)
          , body_(body)
          , obstacles_(std::move(obstacles))
          , low_(std::move(low))
          , high_(std::move(high))
        {
        }
        bool isValid(const ompl::base::State *state) const override
        {
            const FlatState s = readFlatState(si_->getStateSpace().get(), state);
            return inside(s.p()) && !obstacles_->collides(body_, EllipsoidBody::pose(s.p(), s.a()));
        }
        bool isPrimitiveValid(const Primitive &primitive) const override
        {
            const double T = primitive.duration();
            for (double t : {0.0, 0.5 * T, T})
                if (!inside(primitive.evaluate(t).p()))
                    return false;
            const double speed = primitive.maxAbs(1).maxCoeff();
            const int n = std::max(1, static_cast<int>(std::ceil(speed * T / body_.radius())));
            for (int i = 0; i <= n; ++i)
            {
                const FlatState s = primitive.evaluate(i * (T / n));
                if (obstacles_->collides(body_, EllipsoidBody::pose(s.p(), s.a())))
                    return false;
            }
            return true;
        }

    private:
        bool inside(const Vec3 &p) const
        {
            constexpr double kSlack = 1e-3;  // theirs: a . p - b > 1e-3 is outside
            return (p - high_).maxCoeff() <= kSlack && (low_ - p).maxCoeff() <= kSlack;
        }
        EllipsoidBody body_;
        ObstaclesPtr obstacles_;
        Vec3 low_, high_;
    };

}  // namespace flatlattice::bench
