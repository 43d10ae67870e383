#include "planner/LatticeSearch.h"

#include "flatlattice/core/Flatness.h"
#include "flatlattice/core/FlightLimits.h"
#include "flatlattice/core/PrimitiveValidityChecker.h"
#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "planner/HopField.h"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace flatlattice::detail
{
    namespace ob = ompl::base;
    namespace oc = ompl::control;

    namespace
    {
        /// Relative slack of the limit checks: exact maxima may round one ulp above a limit they meet.
        constexpr double kLimitSlack = 1e-12;
        constexpr double kPi = 3.14159265358979323846;
        /// A start derivative is on the lattice when it is this close (relative) to a grid multiple.
        constexpr double kOnLatticeTolerance = 1e-9;
        /// The hash's weight of the yaw's coordinate (see hashDelta).
        constexpr std::uint64_t kYawWeight = hashWeights()[kYawSlot];
        /// Lattice coordinates beyond this magnitude would lose exactness.
        constexpr long long kMaxCoordinate = 1LL << 52;
        /// Hierarchical mode with patience: the guided search keeps the prior while it comes closer
        /// to the goal at least once in this many expansions (or patience x the priors' expansions).
        constexpr double kMinGuidedExpansions = 1000.0;
        /// Largest memory of the shape cache; beyond it, children are checked as if uncached.
        constexpr std::size_t kMaxShapeCacheBytes = std::size_t{64} << 20;
        /// The shape cache's size from which it takes all of kMaxShapeCacheBytes (see shapeOf()).
        constexpr std::size_t kShapeCacheRoomAfter = std::size_t{4} << 20;
        /// States the search reserves room for up front (grown as needed): enough for a small query
        /// such as the corridor's A*, which growing from empty would reallocate repeatedly.
        constexpr std::size_t kReservedStates = 2048;
        /// Open-list entries reserved up front (grown as needed), for the same reason.
        constexpr std::size_t kReservedOpenEntries = 2048;
        /// Analytic expansion: the longest shot, in pieces of tau, and the shots checked per state.
        constexpr unsigned int kShotPieces = 16;
        constexpr unsigned int kShotsChecked = 2;
        /// Inside an expansion the termination condition is polled before every this many
        /// successors (and before each expansion): a poll is a call through std::function, too
        /// costly to make before every successor, and eight successors take a small fraction of a
        /// millisecond even with 125 inputs (doc/reliability.md measures the latency).
        constexpr std::size_t kTerminationStride = 8;
        /// Checks run ahead from this expansion on, or from the expansion after the search has found
        /// kAheadAfterCollisions candidates in collision: a short search with few failing checks
        /// gains less than handing its candidates to other threads costs (the window at
        /// acceleration, 1,125 expansions at epsilon 1: 20.4 ms on one thread, 22.1 ms with checks
        /// ahead from the start), while one next to a gap fails some 50 checks per expansion and
        /// gains from its first few dozen expansions on.
        constexpr unsigned long long kAheadAfter = 2000;
        constexpr unsigned long long kAheadAfterCollisions = 1000;
        /// ShapeChild::next before it is looked up.
        constexpr int kShapeUnknown = -2;
        /// Slack of the cached bounding box against the position bounds (relative to the position and
        /// the bound): it covers the rounding of p + (box at p = 0) against the box at p.
        constexpr double kShapeBoxSlack = 1e-9;
        /// kBinomial[n][k] = C(n, k) for n <= 4.
        constexpr long long kBinomial[kMaxOrder + 1][kMaxOrder + 1] = {
            {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};
    }  // namespace

    // ---- PrimitiveChecks -------------------------------------------------------------------

    PrimitiveChecks::PrimitiveChecks(const LatticePlannerSettings &settings, ob::SpaceInformationPtr si,
                                     unsigned int dim)
      : settings_(settings)
      , si_(std::move(si))
      , dim_(dim)
      , flatSpace_(dynamic_cast<const FlatStateSpace *>(si_->getStateSpace().get()))
      , checker_(si_->getStateValidityChecker())
      , whole_(dynamic_cast<const PrimitiveValidityChecker *>(checker_.get()))
      , scratch_(si_->allocState())
    {
        // Both supported spaces are RealVectorStateSpaces whose first dim values are position.
        const auto &bounds = si_->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
        double extent = 0.0;
        for (unsigned int i = 0; i < dim_; ++i)
        {
            low_[i] = bounds.low[i];
            high_[i] = bounds.high[i];
            extent += (bounds.high[i] - bounds.low[i]) * (bounds.high[i] - bounds.low[i]);
        }
        sampleSpacing_ = si_->getStateValidityCheckingResolution() * std::sqrt(extent);
        const auto *csi = dynamic_cast<const oc::SpaceInformation *>(si_.get());
        const auto *cspace =
            csi != nullptr ? dynamic_cast<const oc::RealVectorControlSpace *>(csi->getControlSpace().get()) : nullptr;
        // (the controls may hold the yaw rate too, after the input: controlsYawRate)
        yawControl_ = csi != nullptr && controlsYawRate(*csi);
        if (whole_ == nullptr && cspace != nullptr && cspace->getDimension() == dim_ + (yawControl_ ? 1 : 0) &&
            settings_.collisionSamples == 0)
        {
            control_ = csi;
            input_ = csi->allocControl();
            propagated_ = si_->allocState();
            steps_ =
                static_cast<unsigned int>(std::max(1.0, std::round(settings_.tau / csi->getPropagationStepSize())));
        }
    }

    PrimitiveChecks::~PrimitiveChecks()
    {
        si_->freeState(scratch_);
        if (control_ != nullptr)
        {
            control_->freeControl(input_);
            si_->freeState(propagated_);
        }
    }

    ob::State *PrimitiveChecks::scratchFor(const FlatState &s) const
    {
        if (flatSpace_ != nullptr)
            flatSpace_->setFlatState(scratch_, s);
        else
            writeFlatState(si_->getStateSpace().get(), s, scratch_);
        return scratch_;
    }

    bool PrimitiveChecks::withinLimits(const Primitive &p) const
    {
        const auto &limits = settings_.limits;
        for (unsigned int m = 1; m <= std::min(settings_.order, 3u); ++m)
            if (p.maxMagnitude(m, settings_.limitNorm) > limits[m] * (1.0 + kLimitSlack))
                return false;
        return withinFlightLimits(p);
    }

    std::array<bool, 3> PrimitiveChecks::axesWithinLimits(const Primitive &p) const
    {
        // maxMagnitude(m, Infinity) is the largest of maxAbs(m)'s axes, each compared alike
        std::array<bool, 3> within{true, true, true};
        for (unsigned int m = 1; m <= std::min(settings_.order, 3u); ++m)
        {
            const Vec3 largest = p.maxAbs(m);
            for (unsigned int a = 0; a < 3; ++a)
                within[a] = within[a] && !(largest[static_cast<int>(a)] > settings_.limits[m] * (1.0 + kLimitSlack));
        }
        return within;
    }

    bool PrimitiveChecks::withinFlightLimits(const Primitive &p) const
    {
        if (!settings_.flightLimited())
            return true;
        // derivatives only, like the limits above: the shape cache holds the verdict
        if ((settings_.thrustMin > 0.0 || !std::isinf(settings_.thrustMax)) &&
            !withinThrust(p, settings_.thrustMin, settings_.thrustMax))
            return false;
        if (!std::isinf(settings_.tiltMaxDeg) && !withinTilt(p, std::min(kPi, settings_.tiltMaxDeg * (kPi / 180.0))))
            return false;
        return std::isinf(settings_.bodyRateMax) || withinBodyRate(p, settings_.bodyRateMax);
    }

    bool PrimitiveChecks::startWithinLimits(const FlatState &s) const
    {
        for (unsigned int m = 1; m < settings_.order; ++m)
        {
            const double mag =
                settings_.limitNorm == LimitNorm::Infinity ? s.d[m].cwiseAbs().maxCoeff() : s.d[m].norm();
            if (mag > settings_.limits[m] * (1.0 + kLimitSlack))
                return false;
        }
        // the heading, where the start moves faster than the threshold (with a velocity: order >= 2)
        if (settings_.headingLimited() && settings_.order >= 2)
        {
            if (std::hypot(s.v().x(), s.v().y()) > settings_.fovMinSpeed &&
                headingAngle(s.yaw, s.v()) > settings_.fovHalfAngleDeg * (kPi / 180.0) * (1.0 + kLimitSlack))
                return false;
        }
        // Thrust and tilt of the start's acceleration, where the state holds one (order >= 3; below
        // it the first primitive sets the acceleration and its own check covers t = 0). The body
        // rate needs the jerk of a primitive: the first one's check covers it.
        if (settings_.order >= 3)
        {
            const double f = (s.a() + Vec3(0.0, 0.0, kGravity)).norm();
            if (f < settings_.thrustMin * (1.0 - kLimitSlack) || f > settings_.thrustMax * (1.0 + kLimitSlack))
                return false;
            if (!std::isinf(settings_.tiltMaxDeg) &&
                Flatness::tilt(s.a()) > settings_.tiltMaxDeg * (kPi / 180.0) * (1.0 + kLimitSlack))
                return false;
        }
        return true;
    }

    unsigned int PrimitiveChecks::samplesFor(const Primitive &p) const
    {
        if (settings_.collisionSamples > 0)
            return settings_.collisionSamples;
        const double speed = settings_.order == 1 ? p.input().norm() : p.maxNorm(1);
        return std::max(1u, static_cast<unsigned int>(std::ceil(speed * p.duration() / sampleSpacing_)));
    }

    bool PrimitiveChecks::withinHeading(const Primitive &p) const
    {
        return !settings_.headingLimited() ||
               flatlattice::withinHeading(p, std::min(kPi, settings_.fovHalfAngleDeg * (kPi / 180.0)),
                                          settings_.fovMinSpeed);
    }

    Verdict PrimitiveChecks::check(const Primitive &p, bool insideBounds, const FlatState *end) const
    {
        // the heading depends on the start's yaw: not part of the shape's cached limits
        if (!withinHeading(p))
            return Verdict::BeyondLimits;
        // Position bounds exactly: the primitive's bounding box (per-axis extrema).
        if (!insideBounds)
        {
            Vec3 lo, hi;
            p.range(0, lo, hi);
            for (unsigned int i = 0; i < dim_; ++i)
                if (lo[i] < low_[i] || hi[i] > high_[i])
                    return Verdict::OutOfBounds;
        }
        if (whole_ != nullptr)
            return whole_->isPrimitiveValid(p) ? Verdict::Valid : Verdict::Collides;
        if (control_ != nullptr)
        {
            double *u = input_->as<oc::RealVectorControlSpace::ControlType>()->values;
            for (unsigned int a = 0; a < dim_; ++a)
                u[a] = p.input()[a];
            if (yawControl_)
                u[dim_] = p.yawRate();
            if (control_->propagateWhileValid(scratchFor(p.start()), input_, steps_, propagated_) != steps_)
                return Verdict::Collides;
            // the state the search keeps for the end (it may differ from the propagated one by
            // rounding), which PathControl::check() also tests
            return end == nullptr || si_->isValid(scratchFor(*end)) ? Verdict::Valid : Verdict::Collides;
        }
        const unsigned int n = samplesFor(p);
        for (unsigned int i = 1; i <= n; ++i)
            if (!si_->isValid(scratchFor(p.stateAt(p.duration() * i / n))))
                return Verdict::Collides;
        return Verdict::Valid;
    }

    void SearchProgress::reset()
    {
        expansions = 0;
        openStates = 0;
        states = 0;
        for (auto &p : pruned)
            p = 0;
    }

    // ---- LatticeSearch ---------------------------------------------------------------------

    LatticeSearch::LatticeSearch(const LatticePlannerSettings &settings, ob::SpaceInformationPtr si, unsigned int dim,
                                 ControlSet inputs, Lqmt lqmt, SearchGoal goal, SearchProgress &progress)
      : settings_(settings)
      , si_(std::move(si))
      , dim_(dim)
      , checks_(settings, si_, dim)
      , U_(std::move(inputs))
      , lqmt_(std::move(lqmt))
      , goal_(goal)
      , progress_(progress)
      , open_(kReservedOpenEntries)
      , epsilon_(settings.epsilon)
      , incumbent_(std::numeric_limits<double>::infinity())
      , closestDistance_(std::numeric_limits<double>::infinity())
    {
        // (before start(): satisfiesGoal() serves the reuse of a solution without a search)
        yawGoal_ = goal_.hasGoalState && U_.hasYaw() && !std::isinf(goal_.yawTolerance);
        yawTurn_ = U_.yawStepsPerTurn();
        // a token stands for a shape from every start yaw: not for a checker whose verdicts turn
        // with the yaw (the heading, which does, is checked before a token is used)
        const PrimitiveValidityChecker *whole = checks_.wholeChecker();
        tokensAllowed_ = whole != nullptr && !(U_.hasYaw() && whole->dependsOnYaw());
    }

    LatticeSearch::~LatticeSearch()
    {
        for (ob::State *s : omplStates_)
            si_->freeState(s);
        shapeChildren_.clear();  // (its room stays)
        if (ShapeChildren *spare = spareShapeChildren();
            spare != nullptr && shapeChildren_.capacity() > spare->capacity())
            spare->swap(shapeChildren_);
    }

    LatticeSearch::ShapeChildren *LatticeSearch::spareShapeChildren()
    {
        // A search may outlive its thread's spare (a planner in a static, or in a thread_local made
        // before it): once the spare is destroyed, `gone` (trivially destructible, so valid until
        // the thread's storage is) says so and no search touches it again.
        static thread_local bool gone = false;
        struct Spare
        {
            ShapeChildren children;
            ~Spare() { gone = true; }
        };
        if (gone)
            return nullptr;
        thread_local Spare spare;
        return &spare.children;
    }

    inline int LatticeSearch::find(const LatticeKey &key, std::uint64_t hash) const
    {
        return index_.find(hash, [&](int id) { return nodes_[static_cast<std::size_t>(id)].key == key; });
    }

    inline double LatticeSearch::positionDistance(const FlatState &s) const
    {
        const Vec3 d = s.p() - goal_.state.p();
        return settings_.goalPerAxis ? d.cwiseAbs().maxCoeff() : d.norm();
    }

    inline double LatticeSearch::goalDistance(const FlatState &s) const
    {
        if (goal_.hasGoalState)  // (with a goal yaw, the turn left beyond its tolerance too, as FlatGoalRegion)
            return positionDistance(s) + (yawGoal_ ? yawGap(s) : 0.0);
        return goal_.region->distanceGoal(checks_.scratchFor(s));
    }

    inline bool LatticeSearch::isGoal(const FlatState &s) const
    {
        if (!goal_.hasGoalState)
            return goal_.region->isSatisfied(checks_.scratchFor(s));
        if (positionDistance(s) > goal_.radius)
            return false;
        if (settings_.order >= 2 && (s.v() - goal_.state.v()).norm() > settings_.goalVelocityTolerance)
            return false;
        if (settings_.order >= 3 && (s.a() - goal_.state.a()).norm() > settings_.goalAccelerationTolerance)
            return false;
        if (yawGoal_ && yawGap(s) > 0.0)
            return false;
        // a GoalState subclass (e.g. FlatGoalRegion) has its own test too: both must hold, so the
        // goal set only shrinks and the heuristic to the ball stays admissible
        return !goal_.subclass || goal_.region->isSatisfied(checks_.scratchFor(s));
    }

    bool LatticeSearch::satisfiesGoal(const FlatState &s) const
    {
        return isGoal(s);
    }

    inline double LatticeSearch::leastTime(const FlatState &s) const
    {
        // rho times this is a lower bound on the plain heuristic, and far cheaper to compute; with
        // the geodesic bound, also the hop field's path length at the largest speed along a
        // primitive on any axis (the limits hold to kLimitSlack): either is a least duration
        double t = lqmt_.timeToBox(s, goal_.state.p(), goal_.radius, settings_.goalPerAxis ? dim_ : 3);
        if (yawGoal_)
            t = std::max(t, yawGap(s) / U_.yawRateMax());  // the yaw turns no faster than that
        return hops_ != nullptr ? std::max(t, hops_->lowerBound(s.p()) / hopSpeed_) : t;
    }

    inline double LatticeSearch::yawGap(const FlatState &s) const
    {
        return std::max(0.0, std::abs(wrapAngle(s.yaw - goal_.state.yaw)) - goal_.yawTolerance);
    }

    inline double LatticeSearch::plainHeuristic(const FlatState &s, double tMin) const
    {
        if (std::isinf(tMin))
            return tMin;  // no valid path reaches the goal from here (the geodesic bound)
        double quick = lqmt_.rho() * tMin;
        if (yawGoal_)
        {
            // the yaw's own LQMT bound: over a remaining duration T >= tMin the yaw must turn by
            // the gap d at least, so its effort is at least d^2 / T (Cauchy-Schwarz), and
            // d^2 / T + rho T is least at T = d / sqrt(rho) (or at tMin)
            const double d = yawGap(s);
            const double rho = lqmt_.rho();
            if (d > 0.0 && rho > 0.0)
            {
                const double T = std::max(tMin, d / std::sqrt(rho));
                quick = std::max(quick, d * d / T + rho * T);
            }
        }
        // admissible LQMT bound to the goal ball or box, target derivatives free; never below the
        // quick bound (the relaxed effort may be negative)
        if (settings_.goalPerAxis)
            return std::max(quick, lqmt_.costToBox(s, goal_.state.p(), goal_.radius, dim_, tMin));
        return std::max(quick, lqmt_.costToBall(s, goal_.state.p(), goal_.radius, tMin));
    }

    double LatticeSearch::heuristic(const FlatState &s, double t) const
    {
        if (!goal_.hasGoalState || epsilon_ == 0.0)
            return 0.0;
        if (prior_ && t < prior_->duration())
        {
            // RA-L 2018 eq. 23-25: LQMT to the prior's state at t (its continuous derivatives
            // fixed), plus the prior's remaining time cost
            return lqmt_.cost(s, prior_->evaluate(t), settings_.order - 2) + lqmt_.rho() * (prior_->duration() - t);
        }
        return plainHeuristic(s, leastTime(s));
    }

    int LatticeSearch::shapeOf(const LatticeKey &key, const FlatState &s)
    {
        LatticeKey shapeKey = key;
        for (unsigned int a = 0; a < 3; ++a)
            shapeKey[a] = 0;     // the position's coordinates (the step count, off the lattice, stays)
        shapeKey[kYawSlot] = 0;  // nor do a child's limits and box depend on the yaw
        const auto it = shapes_.find(shapeKey);
        if (it != shapes_.end())
            return static_cast<int>(it->second);
        if ((shapeChildren_.size() + U_.size()) * sizeof(ShapeChild) > kMaxShapeCacheBytes)
            return -1;
        // a large cache takes its whole room at once, in place of doubling: growing copies it (a
        // search's pause of milliseconds at tens of megabytes) and its new pages fault again
        if (shapeChildren_.size() + U_.size() > shapeChildren_.capacity() &&
            shapeChildren_.capacity() * sizeof(ShapeChild) >= kShapeCacheRoomAfter)
            shapeChildren_.reserve(kMaxShapeCacheBytes / sizeof(ShapeChild));
        FlatState origin = s;
        origin.p().setZero();
        origin.yaw = 0.0;
        const std::size_t first = shapeChildren_.size();
        if (axisShapes_)
        {
            // one primitive per value of each axis (axis a at its value i, or its last): its
            // axes' verdicts, boxes and ends are those of every input with these values, as each
            // axis's polynomial depends on that axis's start and input alone
            std::size_t values = 0;
            for (unsigned int a = 0; a < dim_; ++a)
            {
                values = std::max(values, axisInputs_[a].size());
                axisChildren_[a].resize(axisInputs_[a].size());
            }
            for (std::size_t i = 0; i < values; ++i)
            {
                Vec3 u = Vec3::Zero();
                for (unsigned int a = 0; a < dim_; ++a)
                    u[static_cast<int>(a)] = axisInputs_[a][std::min(i, axisInputs_[a].size() - 1)];
                const Primitive q(origin, u, settings_.tau, settings_.order, dim_);
                const std::array<bool, 3> within = checks_.axesWithinLimits(q);
                Vec3 lo, hi;
                q.range(0, lo, hi);
                const FlatState end = q.end();
                for (unsigned int a = 0; a < dim_; ++a)
                {
                    if (i >= axisInputs_[a].size())
                        continue;
                    AxisChild &child = axisChildren_[a][i];
                    child.withinLimits = within[a];
                    child.lo = lo[static_cast<int>(a)];
                    child.hi = hi[static_cast<int>(a)];
                    for (unsigned int m = 0; m < settings_.order; ++m)
                        child.end[m] = end.d[m][static_cast<int>(a)];
                }
            }
        }
        for (std::size_t c = 0; c < U_.size(); ++c)
        {
            ShapeChild child{false, {}, {}, FlatState{}, nullptr, false, kShapeUnknown};
            Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
            if (axisShapes_)
            {
                child.withinLimits = true;
                for (unsigned int a = 0; a < dim_; ++a)
                {
                    const AxisChild &axis = axisChildren_[a][inputAxes_[c][a]];
                    child.withinLimits = child.withinLimits && axis.withinLimits;
                    lo[static_cast<int>(a)] = axis.lo;
                    hi[static_cast<int>(a)] = axis.hi;
                    for (unsigned int m = 0; m < settings_.order; ++m)
                        child.end.d[m][static_cast<int>(a)] = axis.end[m];
                }
                child.end.yaw = origin.yaw + U_.yawRate(c) * settings_.tau;  // (Primitive::yaw(tau))
                if (child.withinLimits && settings_.flightLimited())
                    child.withinLimits = checks_.withinFlightLimits(
                        Primitive(origin, U_[c], settings_.tau, settings_.order, dim_, U_.yawRate(c)));
            }
            else
            {
                const Primitive q(origin, U_[c], settings_.tau, settings_.order, dim_, U_.yawRate(c));
                child.withinLimits = checks_.withinLimits(q);
                child.end = q.end();
                if (child.withinLimits)
                    q.range(0, lo, hi);
            }
            if (!child.withinLimits)
            {
                shapeChildren_.push_back(child);  // (its box is never read: the child is pruned first)
                continue;
            }
            for (unsigned int a = 0; a < 3; ++a)
            {
                child.lo[a] = static_cast<float>(lo[a]);
                if (static_cast<double>(child.lo[a]) > lo[a])
                    child.lo[a] = std::nextafter(child.lo[a], -std::numeric_limits<float>::infinity());
                child.hi[a] = static_cast<float>(hi[a]);
                if (static_cast<double>(child.hi[a]) < hi[a])
                    child.hi[a] = std::nextafter(child.hi[a], std::numeric_limits<float>::infinity());
            }
            shapeChildren_.push_back(child);
        }
        shapes_.emplace(shapeKey, first);
        return static_cast<int>(first);
    }

    inline Verdict LatticeSearch::candidateValid(const Node &parent, int control, bool inside, const FlatState &end)
    {
        // through the shape's token, the shape's work is done once per search, not once per candidate
        const std::size_t c = static_cast<std::size_t>(control);
        const PrimitiveValidityChecker *whole = checks_.wholeChecker();
        if (inside && tokensAllowed_ && settings_.headingLimited() &&
            !checks_.withinHeading(Primitive(parent.s, U_[c], settings_.tau, settings_.order, dim_, U_.yawRate(c))))
            return Verdict::BeyondLimits;  // (the heading first: the token answers for the collisions alone)
        if (inside && tokensAllowed_)
            if (const ShapeToken token =
                    tokenOf(shapeChildren_[static_cast<std::size_t>(parent.shape) + c], parent.s, control))
                if (const std::optional<bool> answer = whole->isTranslatedValid(token, parent.s.p()))
                    return *answer ? Verdict::Valid : Verdict::Collides;
        return checks_.check(Primitive(parent.s, U_[c], settings_.tau, settings_.order, dim_, U_.yawRate(c)), inside,
                             &end);
    }

    inline ShapeToken LatticeSearch::tokenOf(ShapeChild &child, const FlatState &parent, int control)
    {
        if (!child.tokenAsked)
        {
            child.tokenAsked = true;
            const std::size_t c = static_cast<std::size_t>(control);
            child.token = checks_.wholeChecker()->shapeToken(
                Primitive(parent, U_[c], settings_.tau, settings_.order, dim_, U_.yawRate(c)));
            tokensSeen_ = tokensSeen_ || child.token != nullptr;
        }
        return child.token;
    }

    inline bool LatticeSearch::aheadAllowed(int shapeIndex, const FlatState &parent, int control, bool inside)
    {
        // an inside candidate goes through its shape's token when there is one (candidateValid):
        // only a candidate checked in full runs ahead
        if (inside && !tokensSeen_ && tokensAllowed_)
            (void)tokenOf(shapeChildren_[static_cast<std::size_t>(shapeIndex + control)], parent, control);
        return !tokensSeen_;
    }

    Verdict LatticeSearch::wholeVerdict(const FlatState &parent, int control, bool inside) const
    {
        const std::size_t c = static_cast<std::size_t>(control);
        return checks_.check(Primitive(parent, U_[c], settings_.tau, settings_.order, dim_, U_.yawRate(c)), inside);
    }

    inline void LatticeSearch::queue(int id)
    {
        auto &n = nodes_[static_cast<std::size_t>(id)];
        open_.push({n.g + epsilon_ * n.h, n.g, n.h, id, -1, ++n.version, false, n.exact, false});
    }

    inline int LatticeSearch::addNode(const FlatState &e, const LatticeKey &key, std::uint64_t hash, double g,
                                      int parent, int control, double t)
    {
        // its heuristic at once, or only the quick bound (see lazy_)
        const bool quick = lazy_ && !prior_;
        const double tMin = quick ? leastTime(e) : 0.0;
        const int id = static_cast<int>(nodes_.size());
        nodes_.emplace_back(e, key, g, quick ? lqmt_.rho() * tMin : heuristic(e, t), parent, control, t, !quick, tMin);
        index_.insert(hash, id);
        return id;
    }

    std::uint64_t LatticeSearch::carry(const LatticeKey &key, LatticeKey &carried, long long &maxCarried) const
    {
        // successor keys: I'_m = sum_{j=m}^{k-1} C(k-m, j-m) I_j + z (per axis), n' = n + 1
        const unsigned int order = settings_.order;
        carried = LatticeKey{};
        maxCarried = 0;
        for (unsigned int m = 0; m < order; ++m)
            for (unsigned int a = 0; a < dim_; ++a)
            {
                long long v = 0;
                for (unsigned int j = m; j < order; ++j)
                    v += kBinomial[order - m][j - m] * key[j * 3 + a];
                carried[m * 3 + a] = v;
                maxCarried = std::max(maxCarried, std::llabs(v));
            }
        carried[kYawSlot] = key[kYawSlot];
        carried[kKeySize - 1] = key[kKeySize - 1];
        return hashSum(carried.data(), kKeySize);
    }

    inline long long LatticeSearch::yawWrap(const LatticeKey &carried, std::size_t c) const
    {
        // the multiple of a whole turn that keeps the child's yaw coordinate within [0, N)
        if (yawTurn_ <= 0)
            return 0;
        const long long y = carried[kYawSlot] + childOffsets_[c][kYawSlot];
        return y >= yawTurn_ ? -yawTurn_ : (y < 0 ? yawTurn_ : 0);
    }

    inline std::uint64_t LatticeSearch::childHash(std::uint64_t carriedHash, std::size_t c, long long wrap) const
    {
        // the hash's sum is linear in the key: the carried sum, the input's offset and the wrap's
        return hashMix(carriedHash + childOffsetHashes_[c] + static_cast<std::uint64_t>(wrap) * kYawWeight);
    }

    std::uint64_t LatticeSearch::childKey(const LatticeKey &carried, std::size_t c, LatticeKey &next) const
    {
        const long long wrap = yawWrap(carried, c);
        for (std::size_t i = 0; i < kKeySize; ++i)
            next[i] = carried[i] + childOffsets_[c][i];
        next[kYawSlot] += wrap;
        return hashMix(hashSum(next.data(), kKeySize));  // (from the key itself)
    }

    inline FlatState LatticeSearch::childState(const Node &parent, std::size_t c) const
    {
        FlatState e = shapeChildren_[static_cast<std::size_t>(parent.shape) + c].end;
        e.p() += parent.s.p();
        e.yaw += parent.s.yaw;  // w tau + yaw, as Primitive::end() makes it (yaw + w tau)
        return e;
    }

    void LatticeSearch::start(const FlatState &start)
    {
        if (goal_.hasGoalState && hops_ != nullptr)
            for (unsigned int a = 0; a < dim_; ++a)
                hopSpeed_ = std::max(hopSpeed_, lqmt_.vMax()[a] * (1.0 + kLimitSlack));
        const unsigned int order = settings_.order;
        const double tau = settings_.tau;
        // Lattice coordinates: derivative m has spacing du tau^{k-m} / (k-m)! per axis.
        const Vec3 du = U_.step();
        std::array<Vec3, kMaxOrder> spacing;
        double fact = 1.0;
        for (unsigned int m = order; m-- > 0;)
        {
            fact *= static_cast<double>(order - m);
            spacing[m] = du * std::pow(tau, order - m) / fact;
        }
        LatticeKey startKey{};
        for (unsigned int m = 1; m < order; ++m)
            for (unsigned int a = 0; a < dim_; ++a)
            {
                const double x = start.d[m][a] / spacing[m][a];
                if (std::abs(x - std::round(x)) > kOnLatticeTolerance * std::max(1.0, std::abs(x)))
                    anchored_ = false;
                else
                    startKey[m * 3 + a] = std::llround(x);
            }
        if (!anchored_)
            startKey.fill(0);
        // A child's key is the parent's carried forward (I_m -> sum_{j=m}^{k-1} C(k-m, j-m) I_j per
        // axis, once per expansion) plus an offset of its input alone: z on every derivative, 1 on
        // the step count when not anchored. The hash's sum is linear, so the offset's share of it
        // is computed here once per input too.
        const std::size_t inputs = U_.size();
        inputCosts_.resize(inputs);
        for (std::size_t c = 0; c < inputs; ++c)
            inputCosts_[c] = (U_[c].squaredNorm() + U_.yawRate(c) * U_.yawRate(c) + lqmt_.rho()) *
                             tau;  // Primitive::cost, before it is built
        axisShapes_ = settings_.limitNorm == LimitNorm::Infinity;
        inputAxes_.assign(inputs, {0u, 0u, 0u});
        for (unsigned int a = 0; a < 3; ++a)
        {
            std::vector<double> &values = axisInputs_[a];
            values.clear();
            for (std::size_t c = 0; c < inputs; ++c)
                values.push_back(U_[c][static_cast<int>(a)]);
            std::sort(values.begin(), values.end());
            values.erase(std::unique(values.begin(), values.end()), values.end());
            for (std::size_t c = 0; c < inputs; ++c)
                inputAxes_[c][a] = static_cast<unsigned int>(
                    std::lower_bound(values.begin(), values.end(), U_[c][static_cast<int>(a)]) - values.begin());
        }
        childOffsets_.assign(inputs, LatticeKey{});
        childOffsetHashes_.resize(inputs);
        for (std::size_t c = 0; c < inputs; ++c)
        {
            const Eigen::Vector3i &z = U_.gridCoordinates(c);
            for (unsigned int m = 0; m < order; ++m)
                for (unsigned int a = 0; a < dim_; ++a)
                {
                    childOffsets_[c][m * 3 + a] = z[static_cast<int>(a)];
                    maxOffset_ = std::max(maxOffset_, std::llabs(z[static_cast<int>(a)]));
                }
            childOffsets_[c][kYawSlot] = U_.yawCoordinate(c);
            childOffsets_[c][kKeySize - 1] = anchored_ ? 0 : 1;
            childOffsetHashes_[c] = hashDelta(childOffsets_[c].data(), kKeySize);
        }

        // A* expands each state once only when the heuristic is consistent. The LQMT bounds are
        // admissible but, each choosing its relaxation per state, not always consistent (on a
        // per-axis goal of EpsilonOneMatchesDijkstraWithGoalRegions A* that never re-opens returns
        // 34 against Dijkstra's 33), so at epsilon <= 1 without a prior a cheaper path to an
        // expanded state re-opens it: the plan is then the lattice optimum. (Inflated or
        // prior-guided searches claim no optimality: no re-opening; the anytime search's last
        // round, at epsilon 1, re-opens: see lowerEpsilon().)
        reopen_ = epsilon_ <= 1.0 && !prior_;
        guided_ = prior_.has_value();
        // (ARA*, Likhachev et al. 2003) the anytime search's inflated rounds expand a state once: a
        // cheaper path to an expanded state updates it and puts it on the inconsistent list, whose
        // states the next round queues again; the round at epsilon 1 re-opens, as a plain epsilon-1
        // search does. A round's expansions are then about those of the search without anytime at
        // that inflation.
        deferImproved_ = settings_.anytime && !prior_ && epsilon_ > 1.0;
        // Lazy heuristic: with the plain heuristic a new state is queued under g + epsilon times the
        // quick bound, and its heuristic is computed when it first reaches the top (then it is
        // queued again, unless the two are equal). States leave in the order of f as they would
        // with the heuristic computed at once (up to ties), but the states never reached (on the
        // corridor more than half) cost only the quick bound.
        lazy_ = goal_.hasGoalState && epsilon_ > 0.0;
        // Lazy edges: without a prior, a child whose limits and box the
        // shape cache vouches for is queued unchecked, as a candidate (parent, input, g), its end
        // state from the cache; its collision check runs when the candidate reaches the top. A
        // state is expanded through its cheapest candidate that passes, so the expansions are those
        // of checking every child at once (up to ties), but the children never reached are never
        // checked (LatticePlanner.ChecksAChildOnlyWhenItReachesTheTop requires fewer than two checks
        // per expansion; checking each child when made takes about twice as many). A state's g is
        // that of its best checked path. (Dijkstra reaches nearly every state it makes: there lazy
        // edges would only queue more and cost more than checking children when made, so they are
        // off at epsilon 0.)
        lazyEdges_ = !prior_ && epsilon_ > 0.0;
        // Checks ahead: the lazy candidates of a whole-primitive checker, whose verdicts depend on
        // the parent's state and the input alone (see CheckAhead; a checker's shape tokens are
        // asked for as before, and once one exists nothing more runs ahead).
        if (settings_.threads > 1 && lazyEdges_ && checks_.wholeChecker() != nullptr)
            ahead_ = std::make_unique<CheckAhead>(
                settings_.threads - 1, [this](const FlatState &parent, int control, bool inside)
                { return static_cast<std::uint8_t>(wholeVerdict(parent, control, inside)); });

        // Analytic expansion, while the search is inflated (epsilon only decreases): towards a
        // GoalState's (or a FlatGoalRegion's) ball or box, with its velocity and acceleration where
        // the goal sets a tolerance for them (the shot then ends at the goal's own values); not
        // towards goals whose own test is unknown (each shot's end is tested by isGoal() too)
        shotsOn_ = settings_.analyticExpansion && goal_.hasGoalState && (!goal_.subclass || goal_.flatRegion) &&
                   epsilon_ > 1.0;
        if (shotsOn_)
        {
            ShotGoal shotGoal;
            shotGoal.order = order;
            shotGoal.dim = dim_;
            shotGoal.tau = tau;
            shotGoal.rho = lqmt_.rho();
            shotGoal.uMax = Vec3(U_.uMax(), U_.uMax(), U_.uMaxZ());
            shotGoal.position = goal_.state.p();
            shotGoal.radius = goal_.radius;
            // (a FlatGoalRegion's own test is the Euclidean ball, which lies inside the per-axis box)
            shotGoal.perAxis = settings_.goalPerAxis && !goal_.flatRegion;
            shotGoal.fixVelocity = !std::isinf(goal_.velocityTolerance);
            shotGoal.fixAcceleration = !std::isinf(goal_.accelerationTolerance);
            shotGoal.velocity = goal_.state.v();
            shotGoal.acceleration = goal_.state.a();
            shotGoal.maxPieces = kShotPieces;
            shots_ = std::make_unique<GoalShots>(shotGoal);
        }
        nodes_.reserve(std::min<std::size_t>(settings_.maxStates, kReservedStates));
        if (ShapeChildren *spare = spareShapeChildren())
            shapeChildren_.swap(*spare);  // (empty, with the room an earlier search left)
        index_.reserve(std::min<std::size_t>(settings_.maxStates, kReservedStates));
        queue(addNode(start, startKey, hashWords(startKey.data(), startKey.size()), 0.0, -1, -1, 0.0));
        closestDistance_ = goalDistance(start);
        progress_.states = 1;
    }

    inline bool LatticeSearch::priorStalled() const
    {
        return prior_ && settings_.hierarchicalPatience > 0.0 &&
               static_cast<double>(expansions_ - closestAt_) >=
                   std::max(kMinGuidedExpansions,
                            settings_.hierarchicalPatience * static_cast<double>(priorExpansions_));
    }

    void LatticeSearch::dropPrior()
    {
        OMPL_INFORM(
            "LatticePlanner: no state closer to the goal in the last %llu expansions guided by the prior: going on "
            "with the plain heuristic",
            expansions_ - closestAt_);
        prior_.reset();
        open_.clear();
        for (std::size_t i = 0; i < nodes_.size(); ++i)
        {
            auto &n = nodes_[i];
            if (n.closed)
                continue;
            n.h = heuristic(n.s, n.t);
            n.exact = true;
            queue(static_cast<int>(i));
        }
    }

    inline int LatticeSearch::settle(const Entry &top)
    {
        int current = top.node;
        if (top.candidate)
        {
            const int parentId = static_cast<int>(top.link);
            const std::size_t c = static_cast<std::size_t>(top.control);
            // the child's hash from its parent's carried sum (the yaw's coordinate is carried
            // unchanged); its key only when a state of that hash exists or one is made
            const Node &parent = nodes_[static_cast<std::size_t>(parentId)];
            const std::uint64_t hash = childHash(parent.carriedHash, c, yawWrap(parent.key, c));
            LatticeKey key;
            bool keyMade = false;
            auto makeKey = [&]
            {
                if (keyMade)
                    return;
                LatticeKey carried;
                long long maxCarried = 0;
                (void)carry(parent.key, carried, maxCarried);
                // (the two ways to the hash must agree, or states made here would be lost to expand())
                if (childKey(carried, c, key) != hash)
                    throw std::logic_error("flatlattice: a candidate's hash differs from its key's");
                keyMade = true;
            };
            current = index_.find(hash,
                                  [&](int id)
                                  {
                                      makeKey();
                                      return nodes_[static_cast<std::size_t>(id)].key == key;
                                  });
            if (current >= 0)
            {
                const Node &known = nodes_[static_cast<std::size_t>(current)];
                if (top.g >= known.g || (known.closed && !reopen_ && !deferImproved_))
                    return -1;  // a path as cheap is checked, or the state is expanded
            }
            // checked first: a candidate that fails costs no heuristic
            const FlatState end = current >= 0 ? nodes_[static_cast<std::size_t>(current)].s : childState(parent, c);
            const Verdict v = top.slot != CheckAhead::kNoSlot
                                  ? static_cast<Verdict>(ahead_->take(top.slot, parent.s, top.control, top.inside))
                                  : candidateValid(parent, top.control, top.inside, end);
            if (v != Verdict::Valid)
            {
                ++pruned_[static_cast<std::size_t>(v)];
                return -1;
            }
            const double t = parent.t + settings_.tau;
            if (current < 0)
            {
                if (nodes_.size() >= settings_.maxStates)
                    return kFullSettle;
                makeKey();
                current = addNode(end, key, hash, top.g, parentId, top.control, t);
            }
            else
            {
                auto &node = nodes_[static_cast<std::size_t>(current)];
                node.g = top.g;
                node.parent = parentId;
                node.control = top.control;
                node.t = t;
                if (node.closed && !reopen_)
                {
                    markInconsistent(current);  // (deferImproved_: queued again by the next round)
                    return -1;
                }
                node.closed = false;  // (re-opened, when it was expanded: see reopen_)
                ++node.version;       // its older checked entries are stale
            }
        }
        else
        {
            const Node &node = nodes_[static_cast<std::size_t>(current)];
            if (node.closed || top.link != node.version)
                return -1;  // the state is expanded, or it was queued again since
        }
        auto &node = nodes_[static_cast<std::size_t>(current)];
        if (!top.exactKey)
        {
            if (!node.exact)
            {
                node.h = plainHeuristic(node.s, node.tMin);  // (only states made without a prior wait)
                node.exact = true;
            }
            if (node.h > lqmt_.rho() * node.tMin)
            {
                queue(current);  // (a candidate that passed is now the node's checked entry)
                return -1;
            }
        }
        node.closed = true;
        return current;
    }

    LatticeSearch::Step LatticeSearch::expand(int current, const ob::PlannerTerminationCondition &ptc)
    {
        const unsigned int order = settings_.order;
        const double tau = settings_.tau;
        aheadItems_.clear();  // (an expansion stopped early leaves its candidates to the search)
        const FlatState s = nodes_[current].s;
        const LatticeKey key = nodes_[current].key;
        const double g = nodes_[current].g;
        // its shape: through the link from its parent's shape once that link is known (a state's
        // derivatives are its parent's moved by its input), else looked up by key
        const int parentId = nodes_[current].parent;
        const int parentShape = parentId >= 0 ? nodes_[static_cast<std::size_t>(parentId)].shape : -1;
        const std::size_t link = parentShape >= 0 ? static_cast<std::size_t>(parentShape + nodes_[current].control) : 0;
        int shapeIndex = parentShape >= 0 ? shapeChildren_[link].next : kShapeUnknown;
        if (shapeIndex == kShapeUnknown)
        {
            shapeIndex = shapeOf(key, s);
            if (parentShape >= 0)
                shapeChildren_[link].next = shapeIndex;  // (shapeOf may have moved the vector)
        }
        nodes_[current].shape = shapeIndex;
        const ShapeChild *shape = shapeIndex < 0 ? nullptr : &shapeChildren_[static_cast<std::size_t>(shapeIndex)];
        if (shape == nullptr || !lazyEdges_)
            finishShots(current);  // (children checked now are queued now: the shot first)
        LatticeKey carried;
        long long maxCarried = 0;
        const std::uint64_t carriedHash = carry(key, carried, maxCarried);
        nodes_[current].carriedHash = carriedHash;
        const bool mayOverflow = maxCarried > kMaxCoordinate - maxOffset_;
        // a cached box from here lies within the bounds when it lies within these (the slack
        // covers the rounding of p + box against the box at p, and of these differences)
        const Vec3 &low = checks_.positionLow(), &high = checks_.positionHigh();
        Vec3 boxLow, boxHigh;
        for (unsigned int a = 0; a < dim_; ++a)
        {
            const double scale = 1.0 + std::abs(s.p()[a]);
            boxLow[a] = low[a] - s.p()[a] + kShapeBoxSlack * (scale + std::abs(low[a]));
            boxHigh[a] = high[a] - s.p()[a] - kShapeBoxSlack * (scale + std::abs(high[a]));
        }
        const std::size_t inputs = U_.size();
        // The children's look-ups go to random places in the index and in the states: their
        // memory is asked for first, all of it, so that the loads overlap instead of waiting in
        // turn (the slots first, then the states the slots name).
        childHashes_.resize(inputs);
        // The yaw's coordinate is taken modulo N, the steps of a whole turn, within [0, N): the
        // multiple of N a child's coordinate needs (|offset| < N), and its share of the hash's sum.
        const bool turning = yawTurn_ > 0;
        if (turning)
            childYawWraps_.resize(inputs);
        for (std::size_t c = 0; c < inputs; ++c)
        {
            const long long wrap = turning ? yawWrap(carried, c) : 0;
            if (turning)
                childYawWraps_[c] = wrap;
            childHashes_[c] = childHash(carriedHash, c, wrap);
            if (shape == nullptr || shape[c].withinLimits)
                index_.prefetch(childHashes_[c]);
        }
        for (std::size_t c = 0; c < inputs; ++c)
            if (shape == nullptr || shape[c].withinLimits)
                if (const int id = index_.firstWithHash(childHashes_[c]); id >= 0)
                {
                    const Node &n = nodes_[static_cast<std::size_t>(id)];
                    __builtin_prefetch(&n.key);
                    __builtin_prefetch(&n.key[kKeySize - 1]);
                    __builtin_prefetch(&n.closed);
                }
        for (std::size_t c = 0; c < inputs; ++c)
        {
            if (c % kTerminationStride == 0 && c > 0 && ptc())
            {
                queueExpanded(current);
                return Step::Stopped;
            }
            if (shape != nullptr && !shape[c].withinLimits)
            {
                ++pruned_[static_cast<std::size_t>(Verdict::BeyondLimits)];
                continue;
            }
            LatticeKey next;
            for (std::size_t i = 0; i < kKeySize; ++i)
                next[i] = carried[i] + childOffsets_[c][i];
            if (turning)
                next[kYawSlot] += childYawWraps_[c];
            if (mayOverflow &&
                std::any_of(next.begin(), next.end() - 1, [](long long v) { return std::llabs(v) > kMaxCoordinate; }))
                continue;
            const std::uint64_t nextHash = childHashes_[c];
            const int known = find(next, nextHash);
            const double cost = inputCosts_[c];
            if (known >= 0 && ((nodes_[known].closed && !reopen_ && !deferImproved_) || nodes_[known].g <= g + cost))
                continue;
            bool inside = shape != nullptr;  // the cached box lies within the bounds
            for (unsigned int a = 0; inside && a < dim_; ++a)
                inside = static_cast<double>(shape[c].lo[a]) >= boxLow[a] &&
                         static_cast<double>(shape[c].hi[a]) <= boxHigh[a];
            if (shape != nullptr && lazyEdges_)
            {
                // a child that is no state yet is queued under the quick bound of its end state,
                // which settle() makes again when it passes (see Entry)
                double h = 0.0;
                bool exact = true;
                if (known >= 0)
                {
                    h = nodes_[static_cast<std::size_t>(known)].h;
                    exact = nodes_[static_cast<std::size_t>(known)].exact;
                }
                else if (lazy_)
                {
                    h = lqmt_.rho() * leastTime(childState(nodes_[static_cast<std::size_t>(current)], c));
                    exact = false;
                }
                Entry entry{g + cost + epsilon_ * h,
                            g + cost,
                            h,
                            current,
                            static_cast<int>(c),
                            static_cast<unsigned int>(current),
                            true,
                            exact,
                            inside};
                if (aheadOn_ && aheadAllowed(shapeIndex, s, static_cast<int>(c), inside))
                {
                    entry.slot = ahead_->newSlot();
                    if (entry.slot != CheckAhead::kNoSlot)
                        aheadItems_.push_back({entry.f, {entry.slot, static_cast<int>(c), inside}});
                }
                expandEntries_.push_back(entry);  // (queued by queueExpanded())
                continue;
            }
            const Primitive p(s, U_[c], tau, order, dim_, U_.yawRate(c));
            if (shape == nullptr && !checks_.withinLimits(p))
            {
                ++pruned_[static_cast<std::size_t>(Verdict::BeyondLimits)];
                continue;
            }
            std::optional<FlatState> end;  // (only a propagating check tests it)
            if (checks_.checksEnds())
                end = known >= 0 ? nodes_[static_cast<std::size_t>(known)].s : p.end();
            if (const Verdict v = checks_.check(p, inside, end ? &*end : nullptr); v != Verdict::Valid)
            {
                ++pruned_[static_cast<std::size_t>(v)];
                continue;
            }
            if (known >= 0)
            {
                auto &n = nodes_[known];
                n.g = g + cost;
                n.parent = current;
                n.control = static_cast<int>(c);
                n.t = nodes_[current].t + tau;
                if (n.closed && !reopen_)
                {
                    markInconsistent(known);  // (deferImproved_: queued again by the next round)
                    continue;
                }
                n.closed = false;  // (re-opened, when it was expanded: see reopen_)
                if (prior_)
                {
                    n.h = heuristic(n.s, n.t);  // it depends on the time
                    n.exact = true;
                }
                queue(known);
            }
            else
            {
                if (nodes_.size() >= settings_.maxStates)
                    return Step::Full;
                queue(
                    addNode(p.end(), next, nextHash, g + cost, current, static_cast<int>(c), nodes_[current].t + tau));
            }
        }
        if (!aheadItems_.empty())
        {
            // the candidates most likely to reach the top first
            std::sort(aheadItems_.begin(), aheadItems_.end(),
                      [](const auto &a, const auto &b) { return a.first < b.first; });
            std::vector<CheckAhead::Item> items = ahead_->itemList();
            for (const auto &item : aheadItems_)
                items.push_back(item.second);
            aheadItems_.clear();
            ahead_->submit(s, std::move(items));
        }
        queueExpanded(current);
        return Step::Continue;
    }

    void LatticeSearch::queueExpanded(int current)
    {
        // the shot first, then the candidates in the order made: as though tried before the
        // expansion, and the open list's ties as they would be
        finishShots(current);
        for (const Entry &e : expandEntries_)
            open_.push(e);
        expandEntries_.clear();
    }

    inline void LatticeSearch::publishProgress()
    {
        progress_.expansions = expansions_;
        progress_.openStates = open_.size();
        progress_.states = nodes_.size();
        for (std::size_t v = 1; v < pruned_.size(); ++v)
            progress_.pruned[v] = pruned_[v];
    }

    LatticeSearch::Outcome LatticeSearch::run(const ob::PlannerTerminationCondition &ptc)
    {
        // the workers run while the search does (a stopped search holds no threads)
        // (and a trial left posted by an exception is dropped: a search run again posts its own)
        struct StopAhead
        {
            CheckAhead *ahead;
            bool *posted;
            ~StopAhead()
            {
                if (ahead == nullptr)
                    return;
                if (*posted)
                    ahead->discard();
                *posted = false;
                ahead->stop();
            }
        } stopAhead{ahead_.get(), &shotPosted_};
        // the progress counters hold the search as it ends, whichever way it does
        struct PublishAtEnd
        {
            LatticeSearch *search;
            ~PublishAtEnd() { search->publishProgress(); }
        } publishAtEnd{this};
        for (;;)
        {
            if (open_.empty())
            {
                // (anytime) the round ran out of open states: the inconsistent ones go on
                if (hasIncumbent() && !inconsistent_.empty())
                {
                    lowerEpsilon();
                    continue;
                }
                break;
            }
            if (expansions_ >= pauseAt_)
                return Outcome::Paused;
            if (ptc() || expansions_ >= settings_.maxExpansions)
            {
                adoptShot();
                return Outcome::Stopped;
            }
            if (priorStalled())
            {
                dropPrior();
                continue;
            }
            const Entry top = open_.top();
            if (hasIncumbent() && top.f >= incumbent_)
            {
                // (anytime) no open entry is below the incumbent at this inflation: the round ends
                if (epsilon_ <= 1.0)
                {
                    proven_ = !guided_;  // nor below it at epsilon 1: the incumbent is the optimum
                    return found_ >= 0 ? Outcome::Found : Outcome::Exhausted;
                }
                lowerEpsilon();
                continue;
            }
            if (std::isinf(top.f))
            {
                open_.clear();  // every open state has an infinite bound: none leads to the goal
                continue;
            }
            open_.pop();
            if (hasIncumbent() && !prior_ && top.g + top.h >= incumbent_)
                continue;  // (anytime) a lower bound no cheaper than the incumbent
            const int current = settle(top);
            if (current == kFullSettle)
            {
                open_.push(top);  // (checked again when the search goes on)
                adoptShot();
                return Outcome::Full;
            }
            if (current < 0)
                continue;
            if (isGoal(nodes_[current].s))
            {
                // its cost along its path as the parents now hold it: an expanded state on the way
                // may have been reached more cheaply since the goal's own cost was summed
                nodes_[current].g = pathCost(current);
                if (deferImproved_)
                    nodes_[current].closed = false;  // (never expanded: a cheaper path to it counts now)
                const double g = nodes_[current].g;
                if (!settings_.anytime)
                {
                    found_ = closest_ = current;
                    closestDistance_ = 0.0;
                    return Outcome::Found;
                }
                if (g < incumbent_)
                {
                    incumbent_ = g;
                    found_ = closest_ = current;
                    closestDistance_ = 0.0;
                    if (onSolution_ && onSolution_(current, epsilon_))
                        return Outcome::Found;
                }
                continue;  // a goal state is not expanded
            }
            ++expansions_;
            aheadOn_ = ahead_ && (expansions_ >= kAheadAfter ||
                                  pruned_[static_cast<std::size_t>(Verdict::Collides)] >= kAheadAfterCollisions);
            const double dist = goalDistance(nodes_[current].s);
            if (shotsOn_ && epsilon_ > 1.0)
            {
                if (aheadOn_ && !tokensSeen_)
                    postShots(current, ptc);  // (adopted within expand())
                else
                    tryShot(current, ptc);
            }
            if (dist < closestDistance_)
            {
                closestDistance_ = dist;
                closest_ = current;
                closestAt_ = expansions_;
            }
            const Step step = expand(current, ptc);
            publishProgress();
            if (step != Step::Continue)
            {
                // expanded again when the search goes on: its children made so far are found by key
                nodes_[current].closed = false;
                queue(current);
                adoptShot();
                return step == Step::Full ? Outcome::Full : Outcome::Stopped;
            }
        }
        publishProgress();
        if (hasIncumbent())
            proven_ = !guided_;  // (anytime) every cheaper candidate was ruled out
        return found_ >= 0 ? Outcome::Found : Outcome::Exhausted;
    }

    double LatticeSearch::startBound() const
    {
        if (!goal_.hasGoalState || nodes_.empty())
            return 0.0;
        const FlatState &s = nodes_.front().s;
        return plainHeuristic(s, leastTime(s));
    }

    void LatticeSearch::tryShot(int current, const ob::PlannerTerminationCondition &ptc)
    {
        prepareTrial(current, shotTrial_, ptc);
        runTrial(shotTrial_);
        adoptTrial(current, shotTrial_);
    }

    void LatticeSearch::prepareTrial(int current, ShotTrial &trial, const ob::PlannerTerminationCondition &ptc) const
    {
        // the termination condition asked once, before the trial, however it runs
        trial.stopped = ptc();
        const Node &node = nodes_[static_cast<std::size_t>(current)];
        trial.from = node.s;
        // the yaw turns evenly to the goal's yaw (held where the goal asks for none)
        trial.turn = yawGoal_ ? wrapAngle(goal_.state.yaw - node.s.yaw) : 0.0;
        // only shots cheaper than the anytime search's best and than any shot queued
        trial.below = std::min(incumbent_, bestShot_) - node.g;
    }

    void LatticeSearch::runTrial(ShotTrial &trial) const
    {
        trial.shots.clear();
        trial.checked = 0;
        if (trial.stopped)
            return;
        trial.shots = shots_->from(trial.from, kShotsChecked, trial.turn, U_.yawRateMax(), trial.below);
        trial.valid.assign(trial.shots.size(), 0);
        trial.ends.resize(trial.shots.size());
        for (std::size_t i = 0; i < trial.shots.size(); ++i)
        {
            trial.valid[i] = shotValid(trial.from, trial.shots[i], trial.scratch, trial.ends[i]);
            trial.checked = i + 1;
            if (trial.valid[i])
                break;  // (adoptTrial() checks the next ones if this one ends outside the goal)
        }
    }

    bool LatticeSearch::shotValid(const FlatState &from, const Shot &shot, std::vector<Primitive> &pieces,
                                  FlatState &end) const
    {
        // piece by piece, each checked in full before the next is made: a shot that fails mostly
        // fails at its first pieces, so checking every piece's limits first costs more (CHANGELOG)
        pieces.clear();
        end = from;
        for (const Vec3 &u : shot.inputs)
        {
            pieces.emplace_back(end, u, settings_.tau, settings_.order, dim_, shot.yawRate);
            const Primitive &p = pieces.back();
            end = p.end();
            if (!checks_.withinLimits(p) ||
                checks_.check(p, false, checks_.checksEnds() ? &end : nullptr) != Verdict::Valid)
                return false;
        }
        return true;
    }

    void LatticeSearch::adoptTrial(int current, ShotTrial &trial)
    {
        const double g = nodes_[static_cast<std::size_t>(current)].g;
        const double t = nodes_[static_cast<std::size_t>(current)].t;
        const double tau = settings_.tau;
        for (std::size_t k = 0; k < trial.shots.size(); ++k)
        {
            const Shot &shot = trial.shots[k];
            const std::size_t pieces = shot.inputs.size();
            if (nodes_.size() + pieces > settings_.maxStates)
                return;
            if (k >= trial.checked)
            {
                trial.valid[k] = shotValid(trial.from, shot, trial.scratch, trial.ends[k]);
                trial.checked = k + 1;
            }
            if (!trial.valid[k] || !isGoal(trial.ends[k]))
                continue;
            // the chain of its states: closed, in no index (off the lattice), the last one queued as
            // a goal state under its cost (the last shot checked is this one: its pieces are the
            // trial's scratch)
            const double w = shot.yawRate;
            int parent = current;
            double cost = g;
            for (std::size_t i = 0; i < pieces; ++i)
            {
                const Vec3 &u = shot.inputs[i];
                const int control = static_cast<int>(U_.size() + shotInputs_.size());
                shotInputs_.push_back(u);
                shotYawRates_.push_back(w);
                shotCosts_.push_back((u.squaredNorm() + w * w + lqmt_.rho()) * tau);
                cost += shotCosts_.back();
                const int id = static_cast<int>(nodes_.size());
                nodes_.emplace_back(trial.scratch[i].end(), LatticeKey{}, cost, 0.0, parent, control,
                                    t + static_cast<double>(i + 1) * tau, true, 0.0);
                nodes_.back().closed = i + 1 < pieces;
                parent = id;
            }
            bestShot_ = cost;
            bestShotNode_ = parent;
            queue(parent);
            return;
        }
    }

    void LatticeSearch::postShots(int current, const ob::PlannerTerminationCondition &ptc)
    {
        prepareTrial(current, shotTrial_, ptc);
        ahead_->post([this] { runTrial(shotTrial_); });
        shotPosted_ = true;
    }

    void LatticeSearch::finishShots(int current)
    {
        if (!shotPosted_)
            return;
        ahead_->finish();
        shotPosted_ = false;
        adoptTrial(current, shotTrial_);
    }

    void LatticeSearch::adoptShot()
    {
        if (found_ >= 0 || bestShotNode_ < 0 || (bounded_ && bestShot_ >= incumbent_))
            return;  // (a shot queued before setBound() may be dearer than the bound)
        found_ = closest_ = bestShotNode_;
        closestDistance_ = 0.0;
        if (settings_.anytime)
        {
            incumbent_ = nodes_[static_cast<std::size_t>(found_)].g;
            if (onSolution_)
                (void)onSolution_(found_, epsilon_);  // (the search stops here either way)
        }
    }

    void LatticeSearch::chainTo(int node, std::vector<int> &chain) const
    {
        chain.clear();
        for (int i = node; nodes_[static_cast<std::size_t>(i)].parent >= 0;
             i = nodes_[static_cast<std::size_t>(i)].parent)
            chain.push_back(i);
    }

    double LatticeSearch::pathCost(int node)
    {
        chainTo(node, pathScratch_);
        double g = nodes_[0].g;  // (the start's, 0)
        for (auto it = pathScratch_.rbegin(); it != pathScratch_.rend(); ++it)
            g += inputCost(nodes_[static_cast<std::size_t>(*it)].control);  // (summed as the search sums)
        return g;
    }

    void LatticeSearch::lowerEpsilon()
    {
        const double next = 1.0 + (epsilon_ - 1.0) * settings_.anytimeFactor;
        epsilon_ = next - 1.0 < 0.01 ? 1.0 : next;
        OMPL_DEBUG("LatticePlanner: anytime search: epsilon %g (best cost %g)", epsilon_, incumbent_);
        for (Entry &e : open_.drain())
        {
            if (!e.candidate)
            {
                const Node &n = nodes_[static_cast<std::size_t>(e.node)];
                if (n.closed || e.link != n.version)
                    continue;  // stale
                e.h = n.h;
                e.exactKey = n.exact;
            }
            e.f = e.g + epsilon_ * e.h;
            open_.push(e);
        }
        for (const int id : inconsistent_)
        {
            auto &n = nodes_[static_cast<std::size_t>(id)];
            n.inconsistent = false;
            n.closed = false;
            queue(id);
        }
        inconsistent_.clear();
        if (epsilon_ <= 1.0 && deferImproved_)
        {
            deferImproved_ = false;  // the last round re-opens
            reopen_ = true;
        }
    }

    inline void LatticeSearch::markInconsistent(int id)
    {
        auto &n = nodes_[static_cast<std::size_t>(id)];
        if (n.inconsistent)
            return;
        n.inconsistent = true;
        inconsistent_.push_back(id);
    }

    Trajectory LatticeSearch::trajectoryTo(int node) const
    {
        std::vector<int> chain;
        chainTo(node, chain);
        Trajectory traj(dim_, settings_.order, nodes_[0].s);
        for (auto it = chain.rbegin(); it != chain.rend(); ++it)
        {
            const int c = nodes_[*it].control;
            traj.append(input(c), settings_.tau, yawRate(c));
        }
        return traj;
    }

    const std::vector<ob::State *> &LatticeSearch::omplStates() const
    {
        // PlannerData keeps pointers to the states: they live as long as the search.
        const ob::StateSpace *space = si_->getStateSpace().get();
        for (std::size_t i = omplStates_.size(); i < nodes_.size(); ++i)
        {
            ob::State *s = si_->allocState();
            writeFlatState(space, nodes_[i].s, s);
            omplStates_.push_back(s);
        }
        return omplStates_;
    }
}  // namespace flatlattice::detail
