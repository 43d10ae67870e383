#include "flatlattice/ompl/FlatGoal.h"

#include "core/Validate.h"

#include <cmath>

namespace ob = ompl::base;

namespace flatlattice
{
    namespace
    {
        double requireTolerance(std::string_view name, double value)
        {
            if (std::isnan(value) || value < 0.0)
                detail::fail(name, ">= 0 (+infinity for none)", value);
            return value;
        }
    }  // namespace

    FlatGoalRegion::FlatGoalRegion(const ob::SpaceInformationPtr &si, const FlatState &goal, double positionTolerance,
                                   double velocityTolerance, double accelerationTolerance, double yawTolerance)
      : ob::GoalState(si)
      , goal_(goal)
      , velocityTolerance_(requireTolerance("goal velocity tolerance", velocityTolerance))
      , accelerationTolerance_(requireTolerance("goal acceleration tolerance", accelerationTolerance))
      , yawTolerance_(requireTolerance("goal yaw tolerance", yawTolerance))
    {
        const ob::StateSpace *space = si->getStateSpace().get();
        if (flatDimensionOf(space) == 0)
            throw std::invalid_argument("flatlattice: FlatGoalRegion: state space '" + space->getName() +
                                        "' is neither a FlatStateSpace nor a 2-D or 3-D RealVectorStateSpace");
        const auto *flat = dynamic_cast<const FlatStateSpace *>(space);
        order_ = flat != nullptr ? flat->getOrder() : 1;
        if (!std::isinf(yawTolerance_) && (flat == nullptr || !flat->hasYaw()))
            throw std::invalid_argument("flatlattice: FlatGoalRegion: a goal yaw (yaw tolerance " +
                                        std::to_string(yawTolerance_) + ") needs a FlatStateSpace with yaw");
        if (!std::isinf(yawTolerance_))
            detail::requireFinite("goal yaw", goal.yaw);
        detail::requireNonNegative("goal position tolerance", positionTolerance);
        for (unsigned int m = 0; m < order_; ++m)
            detail::requireFiniteVector(m == 0   ? "goal position"
                                        : m == 1 ? "goal velocity"
                                                 : "goal derivative",
                                        goal.d[m]);
        ob::State *g = si->allocState();
        writeFlatState(space, goal, g);
        setState(g);  // GoalState copies it
        si->freeState(g);
        setThreshold(positionTolerance);
    }

    void FlatGoalRegion::measure(const ob::State *st, double &position, double &excess) const
    {
        const FlatState s = readFlatState(si_->getStateSpace().get(), st);
        position = (s.p() - goal_.p()).norm();
        excess = 0.0;
        // written so that NaN propagates into the excess (std::max would drop it)
        auto add = [&excess](double over)
        {
            if (!(over <= 0.0))
                excess += over;
        };
        if (order_ >= 2)
            add((s.v() - goal_.v()).norm() - velocityTolerance_);
        if (order_ >= 3)
            add((s.a() - goal_.a()).norm() - accelerationTolerance_);
        if (!std::isinf(yawTolerance_))
            add(std::abs(wrapAngle(s.yaw - goal_.yaw)) - yawTolerance_);
    }

    double FlatGoalRegion::distanceGoal(const ob::State *st) const
    {
        double position = 0.0, excess = 0.0;
        measure(st, position, excess);
        return position + excess;
    }

    bool FlatGoalRegion::isSatisfied(const ob::State *st) const
    {
        return isSatisfied(st, nullptr);
    }

    bool FlatGoalRegion::isSatisfied(const ob::State *st, double *distance) const
    {
        double position = 0.0, excess = 0.0;
        measure(st, position, excess);
        if (distance != nullptr)
            *distance = position + excess;
        // NaN fails every comparison: a state that is not finite never satisfies the goal
        return position <= getThreshold() && excess == 0.0;
    }
}  // namespace flatlattice
