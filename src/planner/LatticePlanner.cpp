#include "flatlattice/planner/LatticePlanner.h"

#include "core/Validate.h"
#include "flatlattice/core/Flatness.h"
#include "flatlattice/core/FlightLimits.h"
#include "flatlattice/core/Primitive.h"
#include "flatlattice/core/PrimitiveValidityChecker.h"
#include "flatlattice/ompl/FlatGoal.h"
#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "ompl/OmplCompat.h"
#include "planner/HopField.h"
#include "planner/LatticeSearch.h"
#include "planner/PlannerParameters.h"

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Exception.h>

#include <optional>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <typeinfo>
#include <unordered_map>

namespace flatlattice
{
    namespace ob = ompl::base;
    namespace oc = ompl::control;

    namespace
    {
        /// A number for a message, as printf's %g writes it.
        std::string shortNumber(double v)
        {
            char text[32];
            std::snprintf(text, sizeof text, "%g", v);
            return text;
        }

        /// The planner's one error channel is ompl::Exception (as OMPL's planners throw): the shared
        /// argument checks' std::invalid_argument is rethrown as one, with its message.
        template <class F>
        auto checked(F &&f) -> decltype(f())
        {
            try
            {
                return f();
            }
            catch (const std::invalid_argument &e)
            {
                throw ompl::Exception(e.what());
            }
        }

        /// A setter called by OMPL's ParamSet, whose setParam() returns false (and logs the message)
        /// for a std::invalid_argument: the planner's ompl::Exception is passed on as one.
        template <class F>
        void throughParamSet(F &&f)
        {
            try
            {
                f();
            }
            catch (const ompl::Exception &e)
            {
                throw std::invalid_argument(e.what());
            }
        }

        constexpr std::size_t kMaxHopVoxels = std::size_t{1} << 20;  // the geodesic grid: 5 MB at most
        /// Relative slack of the input-bound check against the limits.
        constexpr double kLimitSlack = 1e-12;

        /// The validity of a lower-order state (the prior search of hierarchical mode): the state
        /// padded with zero derivatives, checked by the original SpaceInformation's checker.
        class LowerOrderChecker : public ob::StateValidityChecker
        {
        public:
            LowerOrderChecker(const ob::SpaceInformationPtr &lower, ob::SpaceInformationPtr original)
              : ob::StateValidityChecker(lower), original_(std::move(original))
            {
            }
            bool isValid(const ob::State *state) const override
            {
                const FlatState s = readFlatState(si_->getStateSpace().get(), state);
                ob::ScopedState<> padded(original_);
                writeFlatState(original_->getStateSpace().get(), s, padded.get());
                return original_->isValid(padded.get());
            }

        private:
            ob::SpaceInformationPtr original_;
        };

        /// The same, for an original checker that validates whole primitives: primitives of any
        /// order go to it unchanged.
        class LowerOrderWholeChecker : public LowerOrderChecker, public PrimitiveValidityChecker
        {
        public:
            LowerOrderWholeChecker(const ob::SpaceInformationPtr &lower, ob::SpaceInformationPtr original,
                                   const PrimitiveValidityChecker *whole)
              : LowerOrderChecker(lower, std::move(original)), whole_(whole)
            {
            }
            bool isPrimitiveValid(const Primitive &primitive) const override
            {
                return whole_->isPrimitiveValid(primitive);
            }
            ShapeToken shapeToken(const Primitive &primitive) const override { return whole_->shapeToken(primitive); }
            std::optional<bool> isTranslatedValid(ShapeToken token, const Vec3 &start) const override
            {
                return whole_->isTranslatedValid(token, start);
            }
            bool dependsOnYaw() const override { return whole_->dependsOnYaw(); }

        private:
            const PrimitiveValidityChecker *whole_;
        };
    }  // namespace

    double inputBound(const LatticePlannerSettings &s)
    {
        if (s.uMax)
            return *s.uMax;
        // The input is the order-th derivative: bounded by its own limit where there is one, and
        // so that one step of tau along an axis moves the derivative below by at most its limit
        // (with the input's own limit alone, a jerk of 60 for 0.2 s moves the acceleration by 12,
        // beyond a limit of 10, and from rest every child breaks it).
        const auto &limits = s.limits;
        if (s.order == 1)
            return limits[1];
        const double below = limits[s.order - 1] / s.tau;
        return s.order <= 3 ? std::min(limits[s.order], below) : below;
    }

    double timeWeight(const LatticePlannerSettings &s)
    {
        if (s.rho)
            return *s.rho;
        const double u = inputBound(s);
        return u * u;
    }

    LatticePlannerSettings lowerOrderSettings(const LatticePlannerSettings &s)
    {
        if (s.order < 2)
            throw ompl::Exception("flatlattice: lowerOrderSettings needs order >= 2 (got " + std::to_string(s.order) +
                                  ")");
        LatticePlannerSettings lower = s;
        lower.order = s.order - 1;
        lower.hierarchical = lower.order >= 2;  // a chain down to velocity control
        lower.anytime = false;                  // a prior guides: its first plan is all it needs
        lower.reuseSolution = false;            // a prior is planned once per solve
        lower.maxExpansions = static_cast<unsigned int>(
            std::max(1.0, std::floor(s.hierarchicalShare * static_cast<double>(s.maxExpansions))));
        lower.rho = timeWeight(s);
        lower.uMax.reset();
        lower.uMaxZ.reset();
        const LatticePlannerSettings unset;
        lower.thrustMin = unset.thrustMin;
        lower.thrustMax = unset.thrustMax;
        lower.tiltMaxDeg = unset.tiltMaxDeg;
        lower.bodyRateMax = unset.bodyRateMax;
        lower.goalYawTolerance = unset.goalYawTolerance;  // (a guide: its yaw is free at the goal)
        lower.fovHalfAngleDeg = unset.fovHalfAngleDeg;
        return lower;
    }

    LatticePlanner::LatticePlanner(const ob::SpaceInformationPtr &si)
      : ob::Planner(si, "LatticePlanner")
      , progress_(std::make_unique<detail::SearchProgress>())
      , heldProgress_(std::make_unique<detail::SearchProgress>())
      , bestCost_(std::numeric_limits<double>::infinity())
    {
        specs_.approximateSolutions = true;
        specs_.optimizingPaths = settings_.anytime;  // (setAnytime keeps it so)
        specs_.directed = true;
        specs_.provingSolutionNonExistence = false;

        const ob::StateSpace *space = si->getStateSpace().get();
        dim_ = flatDimensionOf(space);
        if (dim_ == 0)
            throw ompl::Exception(
                getName(), "needs a FlatStateSpace or a 2-D/3-D RealVectorStateSpace, got '" + space->getName() + "'");
        if (const auto *flat = dynamic_cast<const FlatStateSpace *>(space))
        {
            settings_.order = flat->getOrder();
            settings_.limits = {0.0, flat->getLimits().velocity, flat->getLimits().acceleration,
                                flat->getLimits().jerk};
            settings_.limitNorm = flat->getLimits().norm;
        }

        for (const detail::PlannerParameter &p : detail::plannerParameters())
        {
            params().declareParam<std::string>(
                p.name,
                [this, &p](const std::string &text) {
                    throughParamSet([&] { setParameter(p, checked([&] { return detail::parseParameter(p, text); })); });
                },
                [this, &p] { return detail::formatParameter(p, p.reported(settings_)); });
            params()[p.name].setRangeSuggestion(p.rangeSuggestion);
        }

        const detail::SearchProgress &progress = *progress_;
        addPlannerProgressProperty("expansions INTEGER", [&progress] { return std::to_string(progress.expansions); });
        addPlannerProgressProperty("open states INTEGER", [&progress] { return std::to_string(progress.openStates); });
        addPlannerProgressProperty("states INTEGER", [&progress] { return std::to_string(progress.states); });
        addPlannerProgressProperty("best cost REAL",
                                   [this]
                                   {
                                       std::ostringstream s;
                                       s.precision(17);
                                       s << bestCost_.load();
                                       return s.str();
                                   });
        addPlannerProgressProperty("search exhausted BOOLEAN", [this] { return exhausted_.load() ? "1" : "0"; });
        addPlannerProgressProperty("pruned beyond limits INTEGER",
                                   [this] { return std::to_string(prunedBeyondLimits()); });
        addPlannerProgressProperty("pruned out of bounds INTEGER",
                                   [this] { return std::to_string(prunedOutOfBounds()); });
        addPlannerProgressProperty("pruned in collision INTEGER",
                                   [this] { return std::to_string(prunedInCollision()); });
        addPlannerProgressProperty("prior expansions INTEGER",
                                   [this] { return std::to_string(priorExpansions_.load()); });
    }

    LatticePlanner::~LatticePlanner() = default;

    unsigned long long LatticePlanner::expansions() const
    {
        return progress_->expansions;
    }
    unsigned long long LatticePlanner::prunedBeyondLimits() const
    {
        return progress_->pruned[static_cast<std::size_t>(detail::Verdict::BeyondLimits)];
    }
    unsigned long long LatticePlanner::prunedOutOfBounds() const
    {
        return progress_->pruned[static_cast<std::size_t>(detail::Verdict::OutOfBounds)];
    }
    unsigned long long LatticePlanner::prunedInCollision() const
    {
        return progress_->pruned[static_cast<std::size_t>(detail::Verdict::Collides)];
    }

    detail::ParameterContext LatticePlanner::parameterContext() const
    {
        const auto *flat = dynamic_cast<const FlatStateSpace *>(si_->getStateSpace().get());
        return {flat != nullptr ? flat->getOrder() : 1};
    }

    void LatticePlanner::setParameter(const detail::PlannerParameter &p, double value)
    {
        checked([&] { p.check(parameterContext(), p.name, value); });
        p.assign(settings_, value);
        specs_.optimizingPaths = settings_.anytime;
        if (p.restartsSearch)
            clear();
    }

    void LatticePlanner::setParameter(const char *name, double value)
    {
        setParameter(detail::plannerParameter(name), value);
    }

    void LatticePlanner::setSettings(const LatticePlannerSettings &settings)
    {
        const detail::ParameterContext context = parameterContext();
        for (const detail::PlannerParameter &p : detail::plannerParameters())
            if (const std::optional<double> value = p.field(settings))  // (unset optional fields stay unset)
                checked([&] { p.check(context, p.name, *value); });
        settings_ = settings;
        specs_.optimizingPaths = settings_.anytime;
        clear();
    }

    double LatticePlanner::getUMax() const
    {
        return inputBound(settings_);
    }
    double LatticePlanner::getUMaxZ() const
    {
        return settings_.uMaxZ ? *settings_.uMaxZ : getUMax();
    }
    void LatticePlanner::setPriorTrajectory(std::optional<Trajectory> prior)
    {
        givenPrior_ = std::move(prior);
        clear();
    }

    struct LatticePlanner::HopCache
    {
        Vec3 goal, low, high;
        double radius;
        bool perAxis;
        const PrimitiveValidityChecker *checker;
        /// the SI's checker the field was built for, held so that its address names it while
        /// the cache lives (a checker replaced and freed could see its address reused)
        ob::StateValidityCheckerPtr held;
        std::unique_ptr<detail::HopField> field;
    };

    const detail::HopField *LatticePlanner::hopFieldFor(const detail::PrimitiveChecks &checks, const FlatState &goal,
                                                        double radius)
    {
        const PrimitiveValidityChecker *checker = checks.wholeChecker();
        const double scale = checker != nullptr ? checker->freeSpaceScale() : 0.0;
        if (!(scale > 0.0))
            return nullptr;
        const Vec3 &low = checks.positionLow(), &high = checks.positionHigh();
        if (hopCache_ && hopCache_->goal == goal.p() && hopCache_->radius == radius &&
            hopCache_->perAxis == settings_.goalPerAxis && hopCache_->low == low && hopCache_->high == high &&
            hopCache_->checker == checker)
            return hopCache_->field.get();
        // voxels whose half diagonal is half the scale: a voxel is closed when an obstacle lies
        // within half the scale of its centre
        const double res = scale / std::sqrt(static_cast<double>(dim_));
        auto cache = std::make_shared<HopCache>();
        cache->goal = goal.p();
        cache->low = low;
        cache->high = high;
        cache->radius = radius;
        cache->perAxis = settings_.goalPerAxis;
        cache->checker = checker;
        cache->held = si_->getStateValidityChecker();
        cache->field = std::make_unique<detail::HopField>(
            low, high, dim_, res, [checker](const Vec3 &c, double r) { return checker->blocksCentre(c, r); }, goal.p(),
            radius, settings_.goalPerAxis, kMaxHopVoxels);
        OMPL_DEBUG("%s: geodesic bound over %zu voxels of %g m, %zu closed", getName().c_str(), cache->field->voxels(),
                   cache->field->resolution(), cache->field->closedVoxels());
        hopCache_ = std::move(cache);
        return hopCache_->field.get();
    }

    bool LatticePlanner::plansYaw() const
    {
        const auto *flat = dynamic_cast<const FlatStateSpace *>(si_->getStateSpace().get());
        return flat != nullptr && flat->hasYaw();
    }

    void LatticePlanner::setup()
    {
        ob::Planner::setup();
        const unsigned int order = settings_.order;
        const auto &limits = settings_.limits;
        // An input beyond the limit of the derivative it sets breaks that limit along every
        // primitive it drives: a lattice of such inputs can only be searched into "exhausted".
        static const char *const kInputNames[] = {"", "velocity", "acceleration", "jerk"};
        auto requireWithinLimit = [&](const char *name, double bound)
        {
            if (order <= 3 && bound > limits[order] * (1.0 + kLimitSlack))
                throw ompl::Exception(getName(), std::string(name) + " = " + shortNumber(bound) + " exceeds the " +
                                                     kInputNames[order] + " limit " + shortNumber(limits[order]) +
                                                     " (the input of order " + std::to_string(order) +
                                                     "): every primitive of such an input breaks it; lower " + name +
                                                     " or raise the limit");
        };
        if (!std::isinf(settings_.bodyRateMax) && order < 3)
            throw ompl::Exception(getName(), "body_rate_max = " + shortNumber(settings_.bodyRateMax) +
                                                 " needs order >= 3 (got " + std::to_string(order) +
                                                 "): below jerk control the attitude jumps between primitives");
        if (settings_.thrustMin > settings_.thrustMax)
            throw ompl::Exception(getName(), "thrust_min = " + shortNumber(settings_.thrustMin) +
                                                 " exceeds thrust_max = " + shortNumber(settings_.thrustMax));
        if (settings_.headingLimited() && !plansYaw())
            throw ompl::Exception(getName(), "fov_half_angle = " + shortNumber(settings_.fovHalfAngleDeg) +
                                                 " needs a FlatStateSpace with yaw (the heading is the planned yaw)");
        if (!std::isinf(settings_.goalYawTolerance) && !plansYaw())
            throw ompl::Exception(getName(), "goal_yaw_tolerance = " + shortNumber(settings_.goalYawTolerance) +
                                                 " needs a FlatStateSpace with yaw (the yaw is not planned)");
        if (plansYaw())
        {
            if (std::isinf(settings_.yawRateMax))
                throw ompl::Exception(getName(),
                                      "the state space holds a yaw: set yaw_rate_max (rad/s), the bound of "
                                      "the yaw-rate inputs that plan it");
            if (const auto *csi = dynamic_cast<const oc::SpaceInformation *>(si_.get());
                csi != nullptr && !controlsYawRate(*csi))
                throw ompl::Exception(getName(),
                                      "planning yaw on a control::SpaceInformation needs the yaw rate among its "
                                      "controls (a RealVectorControlSpace of dimension " +
                                          std::to_string(dim_ + 1) +
                                          ", the yaw rate last: makeFlatControlSpaceInformation with a yaw-rate "
                                          "bound), or a geometric SpaceInformation");
            try  // the yaw lattice's own checks (a turn below half a turn per primitive)
            {
                (void)ControlSet(dim_, 1.0, 1).withYaw(settings_.yawRateMax, settings_.yawSamples, settings_.tau);
            }
            catch (const std::invalid_argument &e)
            {
                throw ompl::Exception(getName(), e.what());
            }
        }
        requireWithinLimit("u_max", getUMax());
        if (dim_ == 3)
            requireWithinLimit("u_max_z", getUMaxZ());
        if (const auto *csi = dynamic_cast<const oc::SpaceInformation *>(si_.get()))
        {
            const double tau = settings_.tau;
            const double step = csi->getPropagationStepSize();
            const double steps = std::round(tau / step);
            if (steps < 1.0 || std::abs(steps * step - tau) > 1e-9 * tau)
                throw ompl::Exception(getName(), "tau = " + shortNumber(tau) +
                                                     " s is not a whole multiple of the propagation step size " +
                                                     shortNumber(step) + " s");
            // the returned controls are the inputs: a RealVectorControlSpace of the spatial
            // dimension (and the yaw rate, when the yaw is planned and the controls hold it) whose
            // bounds hold them
            const auto *rv = dynamic_cast<const oc::RealVectorControlSpace *>(csi->getControlSpace().get());
            const bool yawControl = controlsYawRate(*csi);  // (a space with yaw: plansYaw())
            if (rv == nullptr || rv->getDimension() != dim_ + (yawControl ? 1 : 0))
                throw ompl::Exception(getName(), "the control space '" + csi->getControlSpace()->getName() +
                                                     "' is not a RealVectorControlSpace of dimension " +
                                                     std::to_string(dim_) + " (the lattice's inputs)");
            const auto &b = rv->getBounds();
            if (yawControl && (b.low[dim_] > -settings_.yawRateMax || b.high[dim_] < settings_.yawRateMax))
                throw ompl::Exception(getName(), "the control space's yaw-rate bounds [" + shortNumber(b.low[dim_]) +
                                                     ", " + shortNumber(b.high[dim_]) +
                                                     "] do not hold the lattice's yaw rates +-" +
                                                     shortNumber(settings_.yawRateMax) + " (yaw_rate_max)");
            for (unsigned int a = 0; a < dim_; ++a)
            {
                const double u = a == 2 ? getUMaxZ() : getUMax();
                if (b.low[a] > -u || b.high[a] < u)
                    throw ompl::Exception(getName(), "the control space's bounds [" + shortNumber(b.low[a]) + ", " +
                                                         shortNumber(b.high[a]) + "] on axis " + std::to_string(a) +
                                                         " do not hold the lattice's inputs +-" + shortNumber(u) +
                                                         " (" + (a == 2 ? "u_max_z" : "u_max") + ")");
            }
            const unsigned int need = static_cast<unsigned int>(steps);
            requireLatticePropagator(*csi, need);
            if (csi->getMaxControlDuration() < need)
                throw ompl::Exception(getName(), "a primitive of tau = " + shortNumber(tau) + " s takes " +
                                                     std::to_string(need) +
                                                     " propagation steps, beyond the SpaceInformation's maximum "
                                                     "control duration of " +
                                                     std::to_string(csi->getMaxControlDuration()) + " steps");
        }
    }

    void LatticePlanner::requireLatticePropagator(const oc::SpaceInformation &csi, unsigned int steps) const
    {
        // The returned controls are checked by PathControl::check() with this propagator, which
        // must end where the lattice's primitives end: a few propagations from the centre of the
        // bounds at rest, each axis's extreme input and the diagonal, compared with the primitives.
        // (setup() has checked the control space: a RealVectorControlSpace of the dimension)
        const ob::StateSpace *space = si_->getStateSpace().get();
        const auto &bounds = space->as<ob::RealVectorStateSpace>()->getBounds();
        FlatState start;
        for (unsigned int a = 0; a < dim_; ++a)
            start.p()[a] = 0.5 * (bounds.low[a] + bounds.high[a]);
        std::vector<Vec3> inputs;
        const Vec3 bound(getUMax(), getUMax(), getUMaxZ());
        for (unsigned int a = 0; a < dim_; ++a)
            for (double sign : {1.0, -1.0})
            {
                Vec3 u = Vec3::Zero();
                u[a] = sign * bound[a];
                inputs.push_back(u);
            }
        Vec3 diagonal = Vec3::Zero();
        diagonal.head(dim_) = bound.head(dim_);
        inputs.push_back(diagonal);
        ob::State *from = csi.allocState(), *to = csi.allocState();
        oc::Control *control = csi.allocControl();
        writeFlatState(space, start, from);
        std::string problem;
        // with the yaw rate among the controls, the diagonal input turns at yaw_rate_max
        const bool yawControl = controlsYawRate(csi);
        for (std::size_t i = 0; i < inputs.size(); ++i)
        {
            const Vec3 &u = inputs[i];
            double *values = control->as<oc::RealVectorControlSpace::ControlType>()->values;
            for (unsigned int a = 0; a < dim_; ++a)
                values[a] = u[a];
            const double yawRate = yawControl && i + 1 == inputs.size() ? settings_.yawRateMax : 0.0;
            if (yawControl)
                values[dim_] = yawRate;
            csi.propagate(from, control, static_cast<int>(steps), to);
            const FlatState got = readFlatState(space, to);
            const FlatState want = Primitive(start, u, settings_.tau, settings_.order, dim_, yawRate).end();
            if (yawControl && !(std::abs(wrapAngle(got.yaw - want.yaw)) <= 1e-9))
                problem = "the yaw rate " + shortNumber(yawRate) + " held for tau = " + shortNumber(settings_.tau) +
                          " s turns the yaw to " + shortNumber(got.yaw) + " by the propagator and to " +
                          shortNumber(wrapAngle(want.yaw)) + " on the lattice";
            for (unsigned int m = 0; m < settings_.order && problem.empty(); ++m)
                for (unsigned int a = 0; a < dim_ && problem.empty(); ++a)
                    if (!(std::abs(got.d[m][a] - want.d[m][a]) <= 1e-9 * (1.0 + std::abs(want.d[m][a]))))
                        problem = "input (" + shortNumber(u[0]) + ", " + shortNumber(u[1]) +
                                  (dim_ == 3 ? ", " + shortNumber(u[2]) : std::string()) +
                                  ") held for tau = " + shortNumber(settings_.tau) + " s moves derivative " +
                                  std::to_string(m) + " of axis " + std::to_string(a) + " to " +
                                  shortNumber(got.d[m][a]) + " by the propagator and to " + shortNumber(want.d[m][a]) +
                                  " on the lattice";
        }
        csi.freeState(from);
        csi.freeState(to);
        csi.freeControl(control);
        if (!problem.empty())
            throw ompl::Exception(getName(),
                                  "the SpaceInformation's state propagator does not integrate the "
                                  "lattice's primitives (a chain of " +
                                      std::to_string(settings_.order) + " integrators): " + problem +
                                      "; use FlatStatePropagator (makeFlatControlSpaceInformation)");
    }

    void LatticePlanner::clear()
    {
        ob::Planner::clear();
        hopCache_.reset();
        trajectory_.reset();
        analyticPieces_ = 0;
        last_.reset();
        heldPlan_.reset();
        heldFallback_.reset();
        lastProblem_ = {};
        solved_ = false;
        published_ = -1;
        progress_->reset();
        exhausted_ = false;
        bestCost_ = std::numeric_limits<double>::infinity();
    }

    ob::PlannerStatus LatticePlanner::finish(const detail::LatticeSearch &search, int node, bool exact)
    {
        trajectory_ = search.trajectoryTo(node);
        analyticPieces_ = search.shotPieces(node);
        bestCost_ = search.nodes()[static_cast<std::size_t>(node)].g;
        ob::PathPtr path;
        if (auto csi = std::dynamic_pointer_cast<oc::SpaceInformation>(si_))
        {
            path = controlPath(search, node, csi);
        }
        else
            path = geometricPath(search.checks());
        replaceSolution(path, exact, exact ? 0.0 : search.closestDistance());
        return exact ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::APPROXIMATE_SOLUTION;
    }

    void LatticePlanner::replaceSolution(const ob::PathPtr &path, bool exact, double difference)
    {
        if (added_)
        {
            std::vector<ob::PlannerSolution> solutions = pdef_->getSolutions();
            const auto ours = [&](const ob::PlannerSolution &s) { return s.path_ == added_; };
            if (std::any_of(solutions.begin(), solutions.end(), ours))
            {
                // (no way to remove one: the others go back, in the order they were found)
                std::sort(solutions.begin(), solutions.end(),
                          [](const ob::PlannerSolution &a, const ob::PlannerSolution &b)
                          { return a.index_ < b.index_; });
                pdef_->clearSolutionPaths();
                for (const ob::PlannerSolution &s : solutions)
                    if (!ours(s))
                        pdef_->addSolutionPath(s);
            }
        }
        pdef_->addSolutionPath(path, !exact, difference, getName());
        added_ = path;
    }

    std::shared_ptr<oc::PathControl> LatticePlanner::controlPath(const detail::LatticeSearch &search, int node,
                                                                 const oc::SpaceInformationPtr &csi) const
    {
        // The search's own states, from which each primitive was checked (by the propagator, for
        // a plain checker): PathControl::check() then propagates from exactly those states.
        std::vector<int> chain;
        for (int i = node; i >= 0; i = search.nodes()[static_cast<std::size_t>(i)].parent)
            chain.push_back(i);
        const ob::StateSpace *space = si_->getStateSpace().get();
        auto path = std::make_shared<oc::PathControl>(csi);  // (made in place: a copy would clone every state)
        ob::State *state = csi->allocState();
        oc::Control *control = csi->allocControl();
        double *values = control->as<oc::RealVectorControlSpace::ControlType>()->values;
        const bool yawControl = controlsYawRate(*csi);
        for (auto it = chain.rbegin(); it != chain.rend(); ++it)
        {
            const auto &n = search.nodes()[static_cast<std::size_t>(*it)];
            writeFlatState(space, n.s, state);
            if (n.parent < 0)
            {
                path->append(state);
                continue;
            }
            const Vec3 &u = search.input(n.control);
            for (unsigned int a = 0; a < dim_; ++a)
                values[a] = u[a];
            if (yawControl)
                values[dim_] = search.yawRate(n.control);
            path->append(state, control, settings_.tau);
        }
        csi->freeState(state);
        csi->freeControl(control);
        return path;
    }

    bool LatticePlanner::publish(int node, double epsilon)
    {
        // each solution of the anytime search: into the problem definition (which keeps the
        // cheapest), the progress property, OMPL's intermediate-solution callback
        const detail::LatticeSearch &search = *last_;
        finish(search, node, true);
        published_ = node;
        const double cost = search.nodes()[static_cast<std::size_t>(node)].g;
        OMPL_INFORM("%s: anytime solution of cost %g at epsilon %g after %llu expansions", getName().c_str(), cost,
                    epsilon, expansions());
        return announce(cost);
    }

    bool LatticePlanner::announce(double cost)
    {
        const ob::PathPtr path = pdef_->getSolutionPath();
        if (const auto &report = pdef_->getIntermediateSolutionCallback())
        {
            std::vector<const ob::State *> states;
            if (auto *geometric = dynamic_cast<ompl::geometric::PathGeometric *>(path.get()))
                states.assign(geometric->getStates().begin(), geometric->getStates().end());
            else if (auto *control = dynamic_cast<oc::PathControl *>(path.get()))
                states.assign(control->getStates().begin(), control->getStates().end());
            report(this, states, ob::Cost(cost));
        }
        // OMPL's convention: an optimizing planner stops once the objective is satisfied (the
        // objective's cost of a geometric path; of a control path where it can be measured,
        // detail::objectiveCost)
        if (pdef_->hasOptimizationObjective())
        {
            const ob::OptimizationObjectivePtr &objective = pdef_->getOptimizationObjective();
            if (const auto *geometric = dynamic_cast<const ompl::geometric::PathGeometric *>(path.get()))
                return objective->isSatisfied(geometric->cost(objective));
            if (const auto *control = dynamic_cast<const oc::PathControl *>(path.get()))
                if (const std::optional<ob::Cost> measured = detail::objectiveCost(*control, objective))
                    return objective->isSatisfied(*measured);
        }
        return false;
    }

    std::shared_ptr<oc::PathControl> LatticePlanner::controlPath(const Trajectory &trajectory,
                                                                 const oc::SpaceInformationPtr &csi) const
    {
        const ob::StateSpace *space = si_->getStateSpace().get();
        auto path = std::make_shared<oc::PathControl>(csi);
        ob::State *state = csi->allocState();
        oc::Control *control = csi->allocControl();
        double *values = control->as<oc::RealVectorControlSpace::ControlType>()->values;
        const bool yawControl = controlsYawRate(*csi);
        writeFlatState(space, trajectory.start(), state);
        path->append(state);
        for (const Primitive &p : trajectory.primitives())
        {
            writeFlatState(space, p.end(), state);
            for (unsigned int a = 0; a < dim_; ++a)
                values[a] = p.input()[a];
            if (yawControl)
                values[dim_] = p.yawRate();
            path->append(state, control, p.duration());
        }
        csi->freeState(state);
        csi->freeControl(control);
        return path;
    }

    std::optional<Trajectory> LatticePlanner::reusableRest(const Trajectory &previous,
                                                           const detail::LatticeSearch &search,
                                                           const FlatState &start) const
    {
        // the yaw compared modulo whole turns: an OMPL start state holds it wrapped into [-pi, pi],
        // the solution's states turn on continuously
        auto sameJunction = [&](FlatState node)
        {
            node.yaw = start.yaw + wrapAngle(node.yaw - start.yaw);
            return Trajectory::sameJunction(node, start, settings_.order);
        };
        std::size_t from = 0;
        while (from < previous.size() && !sameJunction(previous.primitives()[from].start()))
            ++from;
        if (from == previous.size())
            return std::nullopt;
        const detail::PrimitiveChecks &checks = search.checks();
        Trajectory rest(dim_, settings_.order, start);
        for (std::size_t i = from; i < previous.size(); ++i)
        {
            rest.append(previous.primitives()[i].input(), previous.primitives()[i].duration(),
                        previous.primitives()[i].yawRate());
            const Primitive &p = rest.primitives().back();
            if (!checks.withinLimits(p) || checks.check(p) != detail::Verdict::Valid)
                return std::nullopt;
        }
        if (!search.satisfiesGoal(rest.end()))
            return std::nullopt;
        return rest;
    }

    std::shared_ptr<ompl::geometric::PathGeometric> LatticePlanner::geometricPath(
        const detail::PrimitiveChecks &checks) const
    {
        // states every path_resolution seconds, or the collision samples of each primitive, so that
        // PathGeometric::check() sees the checked states; at order 1 with a checker that certifies
        // every instant of a primitive (PrimitiveValidityChecker), the primitives' ends alone: a
        // primitive is then a straight segment at constant speed (and yaw rate), which the space
        // interpolates exactly, so the motions check() tests are the certified primitives
        const bool endsOnly =
            settings_.pathResolution <= 0.0 && settings_.order == 1 && checks.wholeChecker() != nullptr;
        auto geometric = std::make_shared<ompl::geometric::PathGeometric>(si_);  // (in place, as controlPath)
        const ob::StateSpace *space = si_->getStateSpace().get();
        const FlatStateSpace *flat = checks.flatSpace();
        // the path owns (and frees) the states handed to it: written in place, not cloned, and on a
        // FlatStateSpace made in one allocation
        std::vector<ob::State *> &states = geometric->getStates();
        std::vector<unsigned int> counts;
        counts.reserve(trajectory_->primitives().size());
        std::size_t total = 1;
        for (const Primitive &p : trajectory_->primitives())
        {
            counts.push_back(endsOnly ? 1u
                             : settings_.pathResolution > 0.0
                                 ? static_cast<unsigned int>(std::ceil(p.duration() / settings_.pathResolution))
                                 : checks.samplesFor(p));
            total += counts.back();
        }
        if (flat != nullptr)
            flat->allocStates(total, states);
        else
            for (std::size_t i = 0; i < total; ++i)
                states.push_back(si_->allocState());
        std::size_t next = 0;
        auto write = [&](const FlatState &f)
        {
            if (flat != nullptr)
                flat->setFlatState(states[next++], f);
            else
                writeFlatState(space, f, states[next++]);
        };
        write(trajectory_->start());
        for (std::size_t k = 0; k < counts.size(); ++k)
        {
            const Primitive &p = trajectory_->primitives()[k];
            for (unsigned int i = 1; i <= counts[k]; ++i)
                write(p.stateAt(p.duration() * i / counts[k]));
        }
        return geometric;
    }

    std::optional<Trajectory> LatticePlanner::priorFor(const detail::PrimitiveChecks &checks, const FlatState &start,
                                                       const FlatState &goal, double radius,
                                                       const ob::PlannerTerminationCondition &ptc)
    {
        const unsigned int order = settings_.order;
        if (givenPrior_ && givenPrior_->dim() != dim_)
            throw ompl::Exception(getName(), "the prior trajectory's dimension differs from the space's");
        if (givenPrior_ && order >= 2)
            return givenPrior_;
        if (order < 2 || checks.flatSpace() == nullptr || settings_.epsilon == 0.0)
        {
            OMPL_WARN(
                "%s: hierarchical planning needs order >= 2 on a FlatStateSpace and epsilon > 0; planning "
                "with the plain heuristic",
                getName().c_str());
            return std::nullopt;
        }
        // the same problem one order lower, through the same obstacles and limits
        const LatticePlannerSettings lowerSettings = lowerOrderSettings(settings_);
        const auto &limits = settings_.limits;
        // (with the yaw where the original plans it: the prior starts at the start's yaw and turns
        // it where the checker depends on it)
        auto space = std::make_shared<FlatStateSpace>(
            dim_, order - 1, FlatLimits{limits[1], limits[2], limits[3], settings_.limitNorm}, plansYaw());
        space->setPositionBounds(checks.positionLow(), checks.positionHigh());
        auto si = std::make_shared<ob::SpaceInformation>(space);
        if (checks.wholeChecker() != nullptr)
            si->setStateValidityChecker(std::make_shared<LowerOrderWholeChecker>(si, si_, checks.wholeChecker()));
        else
            si->setStateValidityChecker(std::make_shared<LowerOrderChecker>(si, si_));
        si->setStateValidityCheckingResolution(si_->getStateValidityCheckingResolution());
        si->setup();
        FlatState s = start, g = goal;
        for (unsigned int m = order - 1; m < kMaxOrder; ++m)
            s.d[m] = g.d[m] = Vec3::Zero();
        LatticePlanner lower(si);
        lower.setSettings(lowerSettings);
        lower.setProblemDefinition(makeProblemDefinition(si, s, g, radius));
        lower.setup();
        const ob::PlannerStatus status = lower.solve(ptc);
        priorExpansions_ = lower.expansions() + lower.priorExpansions();
        if (status != ob::PlannerStatus::EXACT_SOLUTION || !lower.getTrajectory())
        {
            // (OMPL 1.5.2's asString() has no text for ABORT: ours, "lattice exhausted", on every version)
            OMPL_WARN("%s: the order-%u prior found no solution (%s); planning with the plain heuristic",
                      getName().c_str(), order - 1,
                      detail::isExhausted(status) ? "lattice exhausted" : status.asString().c_str());
            return std::nullopt;
        }
        OMPL_INFORM("%s: order-%u prior: duration %g s, cost %g, %llu expansions", getName().c_str(), order - 1,
                    lower.getTrajectory()->duration(), lower.getTrajectory()->cost(getRho()), priorExpansions_.load());
        return lower.getTrajectory();
    }

    std::optional<detail::SearchGoal> LatticePlanner::readGoal(bool &valid) const
    {
        const ob::Goal *goal = pdef_->getGoal().get();
        const auto *region = dynamic_cast<const ob::GoalRegion *>(goal);
        if (region == nullptr)
        {
            OMPL_ERROR("%s: unknown goal type (a GoalRegion or GoalState is needed)", getName().c_str());
            return std::nullopt;
        }
        detail::SearchGoal out;
        out.region = region;
        valid = true;
        if (const auto *gs = dynamic_cast<const ob::GoalState *>(goal))
        {
            const ob::State *g = gs->getState();
            out.state = readFlatState(si_->getStateSpace().get(), g);
            out.hasGoalState = true;
            out.subclass = typeid(*gs) != typeid(ob::GoalState);
            out.radius = gs->getThreshold();
            out.yawTolerance = settings_.goalYawTolerance;
            out.velocityTolerance = settings_.goalVelocityTolerance;
            out.accelerationTolerance = settings_.goalAccelerationTolerance;
            if (const auto *flatGoal = dynamic_cast<const FlatGoalRegion *>(gs))
            {
                out.flatRegion = true;
                out.yawTolerance = std::min(out.yawTolerance, flatGoal->yawTolerance());
                out.velocityTolerance = std::min(out.velocityTolerance, flatGoal->velocityTolerance());
                out.accelerationTolerance = std::min(out.accelerationTolerance, flatGoal->accelerationTolerance());
            }
            bool finite = std::isfinite(out.state.yaw);
            for (unsigned int m = 0; m < settings_.order; ++m)
                finite = finite && out.state.d[m].allFinite();
            valid = finite && si_->satisfiesBounds(g) && si_->isValid(g);
        }
        return out;
    }

    std::optional<FlatState> LatticePlanner::firstValidStart(const detail::PrimitiveChecks &checks, unsigned int from,
                                                             unsigned int &index) const
    {
        const ob::StateSpace *space = si_->getStateSpace().get();
        for (unsigned int i = from; i < pdef_->getStartStateCount(); ++i)
        {
            const ob::State *s = pdef_->getStartState(i);
            const FlatState fs = readFlatState(space, s);
            bool finite = std::isfinite(fs.yaw);
            for (unsigned int m = 0; m < settings_.order; ++m)
                finite = finite && fs.d[m].allFinite();
            if (finite && si_->satisfiesBounds(s) && si_->isValid(s) && checks.startWithinLimits(fs))
            {
                index = i;
                return fs;
            }
            OMPL_WARN("%s: skipping a start state that is out of bounds, invalid, not finite or beyond the limits",
                      getName().c_str());
        }
        OMPL_ERROR("%s: no valid start state", getName().c_str());
        return std::nullopt;
    }

    bool LatticePlanner::sameProblem() const
    {
        // the problem of the last search: the same definition, start state and goal (its state and
        // threshold unchanged), no start state added since, and the same validity checker (one
        // replaced, as a replanning loop does for a map that changed, is a new problem)
        if (!last_ || lastProblem_.pdef != pdef_.get() || lastProblem_.goal != pdef_->getGoal().get() ||
            pdef_->getStartStateCount() != lastProblem_.starts ||
            last_->checks().checker() != si_->getStateValidityChecker())
            return false;
        const FlatState start =
            readFlatState(si_->getStateSpace().get(), pdef_->getStartState(lastProblem_.startIndex));
        if (start.yaw != last_->startState().yaw)
            return false;
        for (unsigned int m = 0; m < settings_.order; ++m)
            if (start.d[m] != last_->startState().d[m])
                return false;  // the start states were replaced
        if (const auto *gs = dynamic_cast<const ob::GoalState *>(pdef_->getGoal().get()))
        {
            const FlatState g = readFlatState(si_->getStateSpace().get(), gs->getState());
            for (unsigned int m = 0; m < settings_.order; ++m)
                if (g.d[m] != last_->goal().state.d[m])
                    return false;
            if (gs->getThreshold() != last_->goal().radius)
                return false;
            if (g.yaw != last_->goal().state.yaw)
                return false;
            if (const auto *flatGoal = dynamic_cast<const FlatGoalRegion *>(gs))
                if (std::min(settings_.goalYawTolerance, flatGoal->yawTolerance()) != last_->goal().yawTolerance)
                    return false;
        }
        return true;
    }

    std::unique_ptr<detail::LatticeSearch> LatticePlanner::makeSearch(const detail::SearchGoal &goal, bool holdYaw,
                                                                      detail::SearchProgress &progress) const
    {
        // the heuristic's duration bound: per-axis speed and acceleration limits that hold along
        // every primitive (the limits, and the input's bound for the derivative it sets)
        const unsigned int order = settings_.order;
        const auto &limits = settings_.limits;
        const Vec3 inputBound(getUMax(), getUMax(), getUMaxZ());
        const Vec3 speedBound = order == 1 ? Vec3(inputBound.cwiseMin(limits[1])) : Vec3(Vec3::Constant(limits[1]));
        const Vec3 accelerationBound =
            order == 2 ? Vec3(inputBound.cwiseMin(limits[2])) : Vec3(Vec3::Constant(limits[2]));
        ControlSet inputs(dim_, getUMax(), settings_.uSamples, getUMaxZ());
        // a yaw that neither the goal nor the checker cares about is held: turning it could only
        // add cost (the plan is the one without yaw). A goal whose test is its own (a GoalRegion
        // that is no GoalState, a GoalState subclass other than FlatGoalRegion) may ask for a yaw.
        const auto *whole = dynamic_cast<const PrimitiveValidityChecker *>(si_->getStateValidityChecker().get());
        const bool goalIgnoresYaw = goal.hasGoalState && std::isinf(goal.yawTolerance) &&
                                    (!goal.subclass || dynamic_cast<const FlatGoalRegion *>(goal.region) != nullptr);
        if (!holdYaw && plansYaw() &&
            (!goalIgnoresYaw || settings_.headingLimited() || whole == nullptr || whole->dependsOnYaw()))
            inputs = inputs.withYaw(settings_.yawRateMax, settings_.yawSamples, settings_.tau);
        return std::make_unique<detail::LatticeSearch>(settings_, si_, dim_, std::move(inputs),
                                                       Lqmt(order, getRho(), speedBound, accelerationBound), goal,
                                                       progress);
    }

    ob::PlannerStatus LatticePlanner::solve(const ob::PlannerTerminationCondition &ptc)
    {
        checkValidity();
        if (sameProblem())
        {
            if (solved_ && heldPlan_ && last_->found() < 0)
            {
                // the held-yaw plan, when the yaw search found none cheaper
                trajectory_ = heldPlan_->trajectory;
                analyticPieces_ = heldPlan_->pieces;
                bestCost_ = heldPlan_->cost;
                replaceSolution(heldPlan_->path, true, 0.0);
                return ob::PlannerStatus::EXACT_SOLUTION;
            }
            if (solved_)
                return finish(*last_, last_->found(), true);  // the solution already found
            return runLast(ptc);                              // the search goes on where it stopped
        }
        reused_ = false;
        heldPlan_.reset();
        heldFallback_.reset();
        // what reuse_solution may answer the new problem with: the last exact solution, for the
        // same goal object
        std::optional<Trajectory> previous;
        if (settings_.reuseSolution && solved_ && trajectory_ && lastProblem_.goal == pdef_->getGoal().get())
            previous = trajectory_;
        // a new problem: planned from the start states added since the last search, if any, else
        // from the one it planned from (any start state, for another problem definition)
        const bool samePdef = last_ && lastProblem_.pdef == pdef_.get();
        const unsigned int firstStart = !samePdef                                           ? 0
                                        : pdef_->getStartStateCount() > lastProblem_.starts ? lastProblem_.starts
                                                                                            : lastProblem_.startIndex;
        last_.reset();
        solved_ = false;
        published_ = -1;
        exhausted_ = false;
        progress_->reset();
        priorExpansions_ = 0;
        bool goalValid = false;
        const std::optional<detail::SearchGoal> goal = readGoal(goalValid);
        if (!goal)
            return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
        auto search = makeSearch(*goal, false, *progress_);
        unsigned int startIndex = 0;
        const std::optional<FlatState> start = firstValidStart(search->checks(), firstStart, startIndex);
        if (!start)
            return ob::PlannerStatus::INVALID_START;
        if (!goalValid)
        {
            OMPL_ERROR("%s: the goal state is out of bounds, invalid or not finite", getName().c_str());
            return ob::PlannerStatus::INVALID_GOAL;
        }
        if (const ControlSet &inputs = search->inputs(); inputs.hasYaw() && !std::isinf(goal->yawTolerance))
        {
            // the yaws the lattice reaches are the start's plus whole N-ths of a turn: one must lie
            // within the goal's tolerance, or no search can end (it would run out of states)
            const double step = inputs.yawStep() * settings_.tau;
            const double k = std::round(wrapAngle(goal->state.yaw - start->yaw) / step);
            double nearest = std::numeric_limits<double>::infinity();
            for (const double j : {k - 1.0, k, k + 1.0})
                nearest = std::min(nearest, std::abs(wrapAngle(start->yaw + j * step - goal->state.yaw)));
            if (nearest > goal->yawTolerance + 1e-9)  // (never refused for rounding)
            {
                OMPL_ERROR(
                    "%s: no yaw of the lattice lies within the goal's yaw tolerance %g rad (the yaws it "
                    "reaches are the start's plus multiples of %g rad, 2 pi / %lld, the nearest %g rad from "
                    "the goal's): widen the tolerance or change yaw_rate_max, yaw_samples or tau",
                    getName().c_str(), goal->yawTolerance, step, inputs.yawStepsPerTurn(), nearest);
                return ob::PlannerStatus::INVALID_GOAL;
            }
        }
        if (previous)
            if (std::optional<Trajectory> rest = reusableRest(*previous, *search, *start))
            {
                trajectory_ = std::move(rest);
                // (a shot ends the previous solution: the rest ends with what is left of it)
                analyticPieces_ =
                    std::min<unsigned int>(analyticPieces_, static_cast<unsigned int>(trajectory_->size()));
                bestCost_ = trajectory_->cost(getRho());
                ob::PathPtr path;
                if (auto csi = std::dynamic_pointer_cast<oc::SpaceInformation>(si_))
                    path = controlPath(*trajectory_, csi);
                else
                    path = geometricPath(search->checks());
                replaceSolution(path, true, 0.0);
                lastProblem_ = {pdef_.get(), pdef_->getGoal().get(), pdef_->getStartStateCount(), startIndex};
                solved_ = true;
                reused_ = true;
                OMPL_INFORM("%s: the rest of the last solution (cost %g) still holds: no search", getName().c_str(),
                            bestCost_.load());
                return ob::PlannerStatus::EXACT_SOLUTION;
            }
        if (settings_.hierarchical && goal->hasGoalState)
            search->setPrior(priorFor(search->checks(), *start, goal->state, goal->radius, ptc),
                             priorExpansions_.load());
        const detail::HopField *hops = settings_.geodesicBound && settings_.epsilon > 0.0 && goal->hasGoalState
                                           ? hopFieldFor(search->checks(), goal->state, goal->radius)
                                           : nullptr;
        search->setHopField(hops);
        if (settings_.anytime)
            search->setSolutionCallback([this](int node, double epsilon) { return publish(node, epsilon); });
        search->start(*start);
        // held_yaw: a search with the yaw held takes turns with it, where the start's yaw meets a
        // GoalState's (whose heuristic at the start bounds the yaw lattice's optimum)
        std::unique_ptr<detail::LatticeSearch> held;
        if (settings_.heldYaw && search->inputs().hasYaw() && settings_.epsilon > 1.0 && !settings_.hierarchical &&
            goal->hasGoalState &&
            (std::isinf(goal->yawTolerance) || std::abs(wrapAngle(start->yaw - goal->state.yaw)) <= goal->yawTolerance))
        {
            heldProgress_->reset();
            held = makeSearch(*goal, true, *heldProgress_);
            held->setHopField(hops);
            held->setSolutionCallback([](int, double) { return true; });  // (its first plan ends it)
            held->start(*start);
        }
        last_ = std::move(search);
        lastProblem_ = {pdef_.get(), pdef_->getGoal().get(), pdef_->getStartStateCount(), startIndex};
        if (held)
            if (const std::optional<ob::PlannerStatus> status = takeTurns(held, ptc))
                return *status;
        return runLast(ptc);
    }

    ob::PlannerStatus LatticePlanner::runLast(const ob::PlannerTerminationCondition &ptc)
    {
        last_->setPauseAt(std::numeric_limits<unsigned long long>::max());  // (a turn an exception ended)
        const detail::SearchOutcome outcome = last_->run(ptc);
        if (heldPlan_ && last_->found() < 0)
        {
            // (anytime) nothing cheaper than the held plan, which is the solution
            solved_ = outcome == detail::SearchOutcome::Exhausted;
            OMPL_INFORM("%s: the held-yaw plan (cost %g) stands%s", getName().c_str(), bestCost_.load(),
                        solved_ && last_->proven() ? ": no plan of the yaw lattice is cheaper" : "");
            return ob::PlannerStatus::EXACT_SOLUTION;
        }
        if (heldFallback_ && last_->found() < 0 &&
            (outcome == detail::SearchOutcome::Stopped || outcome == detail::SearchOutcome::Full))
        {
            // stopped without a plan: the held plan above the bound, exact but without the epsilon
            // bound (as a stopped search's shot is)
            OMPL_INFORM(
                "%s: stopped without a plan of the yaw search: the held-yaw plan (cost %g) without the "
                "epsilon bound",
                getName().c_str(), heldFallback_->nodes()[static_cast<std::size_t>(heldFallback_->found())].g);
            return finish(*heldFallback_, heldFallback_->found(), true);
        }
        return report(outcome);
    }

    std::optional<ob::PlannerStatus> LatticePlanner::takeTurns(std::unique_ptr<detail::LatticeSearch> &heldSearch,
                                                               const ob::PlannerTerminationCondition &ptc)
    {
        detail::LatticeSearch &held = *heldSearch;
        using Outcome = detail::SearchOutcome;
        // the planner's search runs on unpaused after the turns, however they end
        struct Unpause
        {
            std::unique_ptr<detail::LatticeSearch> &search;
            ~Unpause()
            {
                if (search)
                    search->setPauseAt(std::numeric_limits<unsigned long long>::max());
            }
        } unpause{last_};
        // turns of as many successors each: 64 expansions of the yaw search, as many of the held
        // search as make as many successors (its inputs are the yaw search's without the yaw rates)
        constexpr unsigned long long kTurn = 64;
        const unsigned long long heldTurn = kTurn * (last_->inputs().size() / held.inputs().size());
        const double bound = settings_.epsilon * last_->startBound();
        for (;;)
        {
            held.setPauseAt(held.expansions() + heldTurn);
            const Outcome h = held.run(ptc);
            priorExpansions_ = held.expansions();
            // (a held search that stopped may hold a plan: the shot it adopts on stopping)
            if (h == Outcome::Found || ((h == Outcome::Stopped || h == Outcome::Full) && held.found() >= 0))
            {
                const double cost = held.nodes()[static_cast<std::size_t>(held.found())].g;
                if (cost > bound)
                {
                    OMPL_INFORM(
                        "%s: the held-yaw plan (cost %g) is above epsilon times the start's bound (%g): "
                        "the yaw search goes on alone",
                        getName().c_str(), cost, bound);
                    heldFallback_ = std::move(heldSearch);  // (the plan of a yaw search stopped without one)
                    break;
                }
                OMPL_INFORM("%s: the held-yaw plan (cost %g, %llu expansions) is within epsilon of the bound %g",
                            getName().c_str(), cost, held.expansions(), bound);
                if (!settings_.anytime)
                {
                    // the solution: the held search is the planner's search now (a solve() of the
                    // same problem again answers from it)
                    solved_ = h == Outcome::Found;  // (a stopped search's plan: resumed on the next solve)
                    last_ = std::move(heldSearch);
                    return finish(*last_, last_->found(), true);
                }
                // the first anytime solution (kept: the held search ends with this solve); the yaw
                // search goes on for cheaper ones, unless the objective is satisfied
                finish(held, held.found(), true);
                published_ = -1;  // (a node of the held search: none of last_'s)
                heldPlan_ = HeldPlan{*trajectory_, analyticPieces_, cost, added_};
                last_->setBound(cost);
                if (announce(cost) || h != Outcome::Found)
                {
                    solved_ = h == Outcome::Found;
                    return ob::PlannerStatus::EXACT_SOLUTION;
                }
                break;
            }
            if (h != Outcome::Paused)
                break;  // no held plan: the yaw search alone
            last_->setPauseAt(last_->expansions() + kTurn);
            const Outcome y = last_->run(ptc);
            if (y != Outcome::Paused)
                return report(y);
            if (last_->found() >= 0)
                break;  // (anytime) the yaw search has a plan, and goes on alone for cheaper ones
        }
        return std::nullopt;
    }

    ob::PlannerStatus LatticePlanner::report(detail::SearchOutcome outcome)
    {
        using Outcome = detail::SearchOutcome;
        const detail::LatticeSearch &search = *last_;
        switch (outcome)
        {
            case Outcome::Found:
                solved_ = true;
                OMPL_INFORM("%s: solution of cost %g after %llu expansions (%zu states)%s", getName().c_str(),
                            search.nodes()[static_cast<std::size_t>(search.found())].g, expansions(),
                            search.nodes().size(),
                            !search.proven()                        ? ""
                            : search.shotPieces(search.found()) > 0 ? ", no dearer than the lattice optimum"
                                                                    : ", the lattice optimum");
                if (settings_.anytime && published_ == search.found())
                    return ob::PlannerStatus::EXACT_SOLUTION;  // (already in the problem definition)
                return finish(search, search.found(), true);
            case Outcome::Exhausted:
                exhausted_ = true;
                OMPL_WARN(
                    "%s: no solution on this lattice: the search graph is exhausted after %llu expansions "
                    "(successors pruned: %llu beyond the limits, %llu outside the bounds, %llu in collision)",
                    getName().c_str(), expansions(), prunedBeyondLimits(), prunedOutOfBounds(), prunedInCollision());
                return detail::exhaustedStatus();
            case Outcome::Full:
                OMPL_WARN("%s: max_states (%u) reached: the search stops", getName().c_str(), settings_.maxStates);
                break;
            case Outcome::Stopped:
            case Outcome::Paused:  // (takeTurns() runs paused searches on)
                break;
        }
        if (search.found() >= 0)
        {
            // the anytime search stopped between improvements: its best solution stands; or the
            // search stopped with a shot queued (LatticeSearch::adoptShot)
            OMPL_INFORM("%s: stopped after %llu expansions at epsilon %g; best cost %g", getName().c_str(),
                        expansions(), search.epsilon(), search.nodes()[static_cast<std::size_t>(search.found())].g);
            if (settings_.anytime && published_ == search.found())
                return ob::PlannerStatus::EXACT_SOLUTION;  // (already in the problem definition)
            return finish(search, search.found(), true);
        }
        if (search.closest() <= 0)
            return ob::PlannerStatus::TIMEOUT;
        OMPL_INFORM("%s: stopped after %llu expansions; approximate solution %g from the goal", getName().c_str(),
                    expansions(), search.closestDistance());
        return finish(search, search.closest(), false);
    }

    void LatticePlanner::getPlannerData(ob::PlannerData &data) const
    {
        ob::Planner::getPlannerData(data);
        if (!last_)
            return;
        const auto &states = last_->omplStates();
        const auto &nodes = last_->nodes();
        data.addStartVertex(ob::PlannerDataVertex(states[0]));
        for (std::size_t i = 1; i < nodes.size(); ++i)
        {
            const auto &n = nodes[i];
            if (n.parent < 0)
                continue;
            const double cost = last_->inputCost(n.control);
            data.addEdge(ob::PlannerDataVertex(states[static_cast<std::size_t>(n.parent)]),
                         ob::PlannerDataVertex(states[i]), ob::PlannerDataEdge(), ob::Cost(cost));
        }
    }

    ob::PlannerPtr allocLatticePlanner(const ob::SpaceInformationPtr &si)
    {
        return std::make_shared<LatticePlanner>(si);
    }
}  // namespace flatlattice
