#include "flatlattice/ompl/FlatStateSpace.h"

#include "core/Validate.h"

#include <ompl/base/ScopedState.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <new>
#include <string>

namespace flatlattice
{
    namespace ob = ompl::base;

    FlatStateSpace::FlatStateSpace(unsigned int dim, unsigned int order, const FlatLimits &limits, bool yaw)
      : ob::RealVectorStateSpace(
            detail::requireRange("dim", dim, 2, 3) * detail::requireRange("order", order, 1, kMaxOrder) + (yaw ? 1 : 0))
      , spatialDim_(dim)
      , order_(order)
      , yaw_(yaw)
    {
        setName("Flat" + getName());
        static const char *names[kMaxOrder] = {"p", "v", "a", "j"};
        static const char *axes[3] = {"x", "y", "z"};
        for (unsigned int m = 0; m < order; ++m)
            for (unsigned int i = 0; i < dim; ++i)
                setDimensionName(m * dim + i, std::string(names[m]) + axes[i]);
        if (yaw)
            setDimensionName(dim * order, "yaw");
        validateLimits(limits);
        limits_ = limits;
        applyBounds(Vec3::Zero(), Vec3::Ones());
    }

    void FlatStateSpace::applyBounds(const Vec3 &low, const Vec3 &high)
    {
        ob::RealVectorBounds b(dimension_);
        for (unsigned int i = 0; i < spatialDim_; ++i)
        {
            b.low[i] = low[i];
            b.high[i] = high[i];
        }
        for (unsigned int m = 1; m < order_; ++m)
            for (unsigned int i = 0; i < spatialDim_; ++i)
            {
                b.low[m * spatialDim_ + i] = -getLimit(m);
                b.high[m * spatialDim_ + i] = getLimit(m);
            }
        if (yaw_)
        {
            b.low[spatialDim_ * order_] = -kYawBound;
            b.high[spatialDim_ * order_] = kYawBound;
        }
        setBounds(b);
    }

    void FlatStateSpace::setPositionBounds(const Vec3 &low, const Vec3 &high)
    {
        for (unsigned int i = 0; i < spatialDim_; ++i)
        {
            detail::requireFinite("position bound low[" + std::to_string(i) + "]", low[i]);
            detail::requireFinite("position bound high[" + std::to_string(i) + "]", high[i]);
            if (!(low[i] < high[i]))
                detail::fail("position bound high[" + std::to_string(i) + "]",
                             "greater than low[" + std::to_string(i) + "] = " + std::to_string(low[i]), high[i]);
        }
        applyBounds(low, high);
    }

    void FlatStateSpace::setPositionBounds(const ob::RealVectorBounds &bounds)
    {
        if (bounds.low.size() != spatialDim_ || bounds.high.size() != spatialDim_)
            detail::fail("position bounds dimension", "equal to the space's dimension " + std::to_string(spatialDim_),
                         static_cast<double>(bounds.low.size()));
        Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
        for (unsigned int i = 0; i < spatialDim_; ++i)
        {
            lo[i] = bounds.low[i];
            hi[i] = bounds.high[i];
        }
        setPositionBounds(lo, hi);
    }

    ob::RealVectorBounds FlatStateSpace::getPositionBounds() const
    {
        ob::RealVectorBounds b(spatialDim_);
        for (unsigned int i = 0; i < spatialDim_; ++i)
        {
            b.low[i] = bounds_.low[i];
            b.high[i] = bounds_.high[i];
        }
        return b;
    }

    void FlatStateSpace::validateLimits(const FlatLimits &limits)
    {
        detail::requirePositive("velocity limit", limits.velocity);
        detail::requirePositive("acceleration limit", limits.acceleration);
        detail::requirePositive("jerk limit", limits.jerk);
    }

    void FlatStateSpace::setLimits(const FlatLimits &limits)
    {
        validateLimits(limits);
        limits_ = limits;
        Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
        for (unsigned int i = 0; i < spatialDim_; ++i)
        {
            lo[i] = bounds_.low[i];
            hi[i] = bounds_.high[i];
        }
        applyBounds(lo, hi);
    }

    double FlatStateSpace::getLimit(unsigned int m) const
    {
        switch (detail::requireRange("derivative order m", m, 1, 3))
        {
            case 1:
                return limits_.velocity;
            case 2:
                return limits_.acceleration;
            default:
                return limits_.jerk;
        }
    }

    Vec3 FlatStateSpace::getDerivative(const ob::State *state, unsigned int m) const
    {
        detail::requireRange("derivative order m", m, 0, order_ - 1);
        const double *values = state->as<StateType>()->values + m * spatialDim_;
        Vec3 r = Vec3::Zero();
        for (unsigned int i = 0; i < spatialDim_; ++i)
            r[i] = values[i];
        return r;
    }

    void FlatStateSpace::setDerivative(ob::State *state, unsigned int m, const Vec3 &value) const
    {
        detail::requireRange("derivative order m", m, 0, order_ - 1);
        double *values = state->as<StateType>()->values + m * spatialDim_;
        for (unsigned int i = 0; i < spatialDim_; ++i)
            values[i] = value[i];
    }

    FlatState FlatStateSpace::getFlatState(const ob::State *state) const
    {
        FlatState s;
        for (unsigned int m = 0; m < order_; ++m)
            s.d[m] = getDerivative(state, m);
        if (yaw_)
            s.yaw = state->as<StateType>()->values[spatialDim_ * order_];
        return s;
    }

    void FlatStateSpace::setFlatState(ob::State *state, const FlatState &s) const
    {
        // (every m < order_ is valid: no per-derivative check, as setDerivative makes)
        double *values = state->as<StateType>()->values;
        for (unsigned int m = 0; m < order_; ++m)
            for (unsigned int i = 0; i < spatialDim_; ++i)
                values[m * spatialDim_ + i] = s.d[m][static_cast<int>(i)];
        if (yaw_)
            values[spatialDim_ * order_] = wrapAngle(s.yaw);
    }

    namespace
    {
        /// States made together by allocStates(): the block goes when the last of them is freed.
        struct StatePool
        {
            std::atomic<std::size_t> live;
        };
        /// A state's slot: the state, then the pool it belongs to (null for one made alone), then
        /// its values, aligned for doubles.
        constexpr std::size_t kPoolOffset = (sizeof(ob::RealVectorStateSpace::StateType) + alignof(StatePool *) - 1) /
                                            alignof(StatePool *) * alignof(StatePool *);
        constexpr std::size_t kValuesOffset =
            (kPoolOffset + sizeof(StatePool *) + alignof(double) - 1) / alignof(double) * alignof(double);
        /// Where the pool is, first in its block, before the slots.
        constexpr std::size_t kSlotsOffset =
            (sizeof(StatePool) + alignof(std::max_align_t) - 1) / alignof(std::max_align_t) * alignof(std::max_align_t);

        ob::State *makeState(char *slot, StatePool *pool)
        {
            auto *state = new (slot) ob::RealVectorStateSpace::StateType();
            *reinterpret_cast<StatePool **>(slot + kPoolOffset) = pool;
            state->values = reinterpret_cast<double *>(slot + kValuesOffset);
            return state;
        }
    }  // namespace

    ob::State *FlatStateSpace::allocState() const
    {
        return makeState(static_cast<char *>(::operator new(kValuesOffset + dimension_ * sizeof(double))), nullptr);
    }

    void FlatStateSpace::allocStates(std::size_t n, std::vector<ob::State *> &out) const
    {
        if (n == 0)
            return;
        const std::size_t slot = (kValuesOffset + dimension_ * sizeof(double) + alignof(std::max_align_t) - 1) /
                                 alignof(std::max_align_t) * alignof(std::max_align_t);
        if (n > (std::numeric_limits<std::size_t>::max() - kSlotsOffset) / slot)
            throw std::bad_alloc();
        out.reserve(out.size() + n);
        auto *block = static_cast<char *>(::operator new(kSlotsOffset + n * slot));
        auto *pool = new (block) StatePool{{n}};
        for (std::size_t i = 0; i < n; ++i)
            out.push_back(makeState(block + kSlotsOffset + i * slot, pool));
    }

    void FlatStateSpace::freeState(ob::State *state) const
    {
        auto *s = static_cast<StateType *>(state);
        char *slot = reinterpret_cast<char *>(s);
        StatePool *pool = *reinterpret_cast<StatePool **>(slot + kPoolOffset);
        s->~StateType();
        if (pool == nullptr)
            ::operator delete(static_cast<void *>(slot));
        else if (pool->live.fetch_sub(1, std::memory_order_acq_rel) == 1)
        {
            pool->~StatePool();
            ::operator delete(static_cast<void *>(pool));
        }
    }

    double FlatStateSpace::distance(const ob::State *state1, const ob::State *state2) const
    {
        if (!yaw_)
            return ob::RealVectorStateSpace::distance(state1, state2);
        const double *a = state1->as<StateType>()->values, *b = state2->as<StateType>()->values;
        const unsigned int yaw = spatialDim_ * order_;
        double sum = 0.0;
        for (unsigned int i = 0; i < yaw; ++i)
            sum += (a[i] - b[i]) * (a[i] - b[i]);
        const double turn = wrapAngle(b[yaw] - a[yaw]);
        return std::sqrt(sum + turn * turn);
    }

    void FlatStateSpace::interpolate(const ob::State *from, const ob::State *to, double t, ob::State *state) const
    {
        if (!yaw_)
        {
            ob::RealVectorStateSpace::interpolate(from, to, t, state);
            return;
        }
        // (read first: `state` may be `from` or `to`)
        const unsigned int yaw = spatialDim_ * order_;
        const double a = from->as<StateType>()->values[yaw], b = to->as<StateType>()->values[yaw];
        ob::RealVectorStateSpace::interpolate(from, to, t, state);
        state->as<StateType>()->values[yaw] = wrapAngle(a + t * wrapAngle(b - a));
    }

    void FlatStateSpace::enforceBounds(ob::State *state) const
    {
        if (yaw_)
        {
            double &yaw = state->as<StateType>()->values[spatialDim_ * order_];
            if (std::isfinite(yaw))
                yaw = wrapAngle(yaw);
        }
        ob::RealVectorStateSpace::enforceBounds(state);
    }

    void FlatStateSpace::registerProjections()
    {
        auto projection = std::make_shared<PositionProjection>(this, spatialDim_, getPositionBounds());
        registerDefaultProjection(projection);
        registerProjection("position", projection);
    }

    PositionProjection::PositionProjection(const ob::StateSpace *space, unsigned int dim,
                                           const ob::RealVectorBounds &positionBounds)
      : ob::ProjectionEvaluator(space), dim_(dim), positionBounds_(positionBounds)
    {
        if (positionBounds.low.size() != dim)
            detail::fail("projection bounds dimension", "equal to " + std::to_string(dim),
                         static_cast<double>(positionBounds.low.size()));
    }

    void PositionProjection::defaultCellSizes()
    {
        cellSizes_.resize(dim_);
        for (unsigned int i = 0; i < dim_; ++i)
            cellSizes_[i] = (positionBounds_.high[i] - positionBounds_.low[i]) / kCellsPerAxis;
        bounds_ = positionBounds_;
    }

    void PositionProjection::project(const ob::State *state, Eigen::Ref<Eigen::VectorXd> projection) const
    {
        const double *values = state->as<ob::RealVectorStateSpace::StateType>()->values;
        for (unsigned int i = 0; i < dim_; ++i)
            projection[i] = values[i];
    }

    unsigned int flatDimensionOf(const ob::StateSpace *space)
    {
        if (const auto *flat = dynamic_cast<const FlatStateSpace *>(space))
            return flat->getSpatialDimension();
        if (const auto *rv = dynamic_cast<const ob::RealVectorStateSpace *>(space))
            if (rv->getDimension() == 2 || rv->getDimension() == 3)
                return rv->getDimension();
        return 0;
    }

    namespace
    {
        unsigned int requireSupported(const ob::StateSpace *space)
        {
            const unsigned int dim = flatDimensionOf(space);
            if (dim == 0)
                throw std::invalid_argument("flatlattice: state space '" + space->getName() +
                                            "' is neither a FlatStateSpace nor a 2-D or 3-D RealVectorStateSpace");
            return dim;
        }
    }  // namespace

    FlatState readFlatState(const ob::StateSpace *space, const ob::State *state)
    {
        const unsigned int dim = requireSupported(space);
        if (const auto *flat = dynamic_cast<const FlatStateSpace *>(space))
            return flat->getFlatState(state);
        FlatState s;
        const double *values = state->as<ob::RealVectorStateSpace::StateType>()->values;
        for (unsigned int i = 0; i < dim; ++i)
            s.p()[i] = values[i];
        return s;
    }

    void writeFlatState(const ob::StateSpace *space, const FlatState &s, ob::State *state)
    {
        const unsigned int dim = requireSupported(space);
        if (const auto *flat = dynamic_cast<const FlatStateSpace *>(space))
        {
            flat->setFlatState(state, s);
            return;
        }
        double *values = state->as<ob::RealVectorStateSpace::StateType>()->values;
        for (unsigned int i = 0; i < dim; ++i)
            values[i] = s.p()[i];
    }

    ompl::base::ProblemDefinitionPtr makeProblemDefinition(const ompl::base::SpaceInformationPtr &si,
                                                           const FlatState &start, const FlatState &goal,
                                                           double tolerance)
    {
        const auto *space = si->getStateSpace().get();
        ompl::base::ScopedState<> s(si), g(si);
        writeFlatState(space, start, s.get());
        writeFlatState(space, goal, g.get());
        auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
        pdef->addStartState(s);
        pdef->setGoalState(g, tolerance);
        return pdef;
    }
}  // namespace flatlattice
