#include "flatlattice/LatticePlanner.h"

#include "HashIndex.h"
#include "HopField.h"
#include "OpenList.h"
#include "Validate.h"
#include "flatlattice/FlatStateSpace.h"
#include "flatlattice/Flatness.h"
#include "flatlattice/FlightLimits.h"
#include "flatlattice/PrimitiveValidityChecker.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Exception.h>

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

        /// Declares a count parameter. OMPL parses integers with std::stol and friends, which read
        /// a leading number only ("3e30" is 3, "2.9" is 2) and take "-1" as 4294967295 for an
        /// unsigned type; a count is parsed here in full, as a whole number in 0..UINT_MAX, and
        /// refused otherwise with a message naming it, before the setter's own range check.
        template <class Setter, class Getter>
        void declareCount(LatticePlanner &planner, const std::string &name, Setter set, Getter get,
                          const std::string &range)
        {
            planner.params().declareParam<std::string>(
                name,
                [&planner, name, set](const std::string &text)
                {
                    const auto first = text.find_first_not_of(" \t");
                    const auto last = text.find_last_not_of(" \t");
                    const std::string t = first == std::string::npos ? "" : text.substr(first, last - first + 1);
                    const bool digits = !t.empty() && t.size() <= 20 &&
                                        t.find_first_not_of("0123456789", t[0] == '-' ? 1 : 0) == std::string::npos &&
                                        t != "-";
                    if (!digits)
                        throw std::invalid_argument("flatlattice: " + name + " must be a whole number (got '" +
                                                    t.substr(0, 40) + "')");
                    const long double v = std::stold(t);  // exact below 2^64: the range test is exact
                    const long long n = v > 1e18L    ? std::numeric_limits<long long>::max()
                                        : v < -1e18L ? std::numeric_limits<long long>::min()
                                                     : static_cast<long long>(v);
                    (planner.*set)(detail::requireRange(name, n, 0, std::numeric_limits<unsigned int>::max()));
                },
                [&planner, get] { return std::to_string((planner.*get)()); });
            planner.params()[name].setRangeSuggestion(range);
        }

        /// Declares a limit whose "unset" is infinity. OMPL's real-number parameters refuse "inf"
        /// (an exception, not false), so the text is parsed here with std::strtod, which reads
        /// "inf" and "infinity", in full; the setter then checks the value's range.
        template <class Setter, class Getter>
        void declareLimit(LatticePlanner &planner, const std::string &name, Setter set, Getter get,
                          const std::string &range)
        {
            planner.params().declareParam<std::string>(
                name,
                [&planner, name, set](const std::string &text)
                {
                    const char *begin = text.c_str();
                    char *end = nullptr;
                    const double v = std::strtod(begin, &end);
                    while (end != nullptr && (*end == ' ' || *end == '\t'))
                        ++end;
                    if (end == begin || end == nullptr || *end != '\0')
                        throw std::invalid_argument("flatlattice: " + name + " must be a number or inf (got '" +
                                                    text.substr(0, 40) + "')");
                    (planner.*set)(v);
                },
                [&planner, get]
                {
                    std::ostringstream s;
                    s.precision(17);
                    s << (planner.*get)();
                    return s.str();
                });
            planner.params()[name].setRangeSuggestion(range);
        }

        /// Defaults, each in one place with its reason.
        constexpr double kDefaultTau = 0.2;          // RA-L 2018's primitives last 0.2 s
        constexpr double kDefaultRho = 10.0;         // the authors' demos weigh time by 10
        constexpr unsigned int kDefaultSamples = 1;  // {-u_max, 0, u_max} per axis
        constexpr unsigned int kDefaultMaxExpansions = 1000000;
        constexpr unsigned int kDefaultMaxStates = 10000000;
        constexpr std::size_t kMaxHopVoxels = std::size_t{1} << 20;  // the geodesic grid: 5 MB at most
        /// Hierarchical mode with patience: the guided search keeps the prior while it comes closer
        /// to the goal at least once in this many expansions (or patience x the priors' expansions).
        constexpr double kMinGuidedExpansions = 1000.0;
        /// Off by default: on the skir query with 125 inputs the order-2 level stalls for long but
        /// then solves guided, and fails within the budget without its prior (doc/design.md).
        constexpr double kDefaultHierarchicalPatience = 0.0;
        /// Relative slack of the limit checks: exact maxima may round one ulp above a limit they meet.
        constexpr double kLimitSlack = 1e-12;
        constexpr double kPi = 3.14159265358979323846;
        /// A start derivative is on the lattice when it is this close (relative) to a grid multiple.
        constexpr double kOnLatticeTolerance = 1e-9;
        /// Lattice coordinates beyond this magnitude would lose exactness.
        constexpr long long kMaxCoordinate = 1LL << 52;
        /// Integer lattice coordinates: 4 derivatives x 3 axes, then the step count n.
        constexpr std::size_t kKeySize = kMaxOrder * 3 + 1;
        using Key = std::array<long long, kKeySize>;

        struct KeyHash
        {
            std::size_t operator()(const Key &k) const
            {
                return static_cast<std::size_t>(detail::hashWords(k.data(), k.size()));
            }
        };

        /// Largest memory of the shape cache (LatticePlanner::Search::shapes); beyond it, children are
        /// checked as if uncached.
        constexpr std::size_t kMaxShapeCacheBytes = std::size_t{64} << 20;
        /// States the search reserves room for up front (grown as needed): enough for a small query
        /// such as the corridor's A*, which growing from empty would reallocate repeatedly.
        constexpr std::size_t kReservedStates = 2048;
        /// Open-list entries reserved up front (grown as needed): enough for what a small query such
        /// as the corridor's A* holds at once.
        constexpr std::size_t kReservedOpenEntries = 2048;
        /// Inside an expansion the termination condition is polled before every this many
        /// successors (and before each expansion): a poll is a call through std::function, too
        /// costly to make before every successor, and eight successors take a small fraction of a
        /// millisecond even with 125 inputs (doc/reliability.md measures the latency).
        constexpr std::size_t kTerminationStride = 8;
        /// LatticePlanner::Search::ShapeChild::next before it is looked up.
        constexpr int kShapeUnknown = -2;
        /// Slack of the cached bounding box against the position bounds (relative to the position and
        /// the bound): it covers the rounding of p + (box at p = 0) against the box at p.
        constexpr double kShapeBoxSlack = 1e-9;

        /// kBinomial[n][k] = C(n, k) for n <= 4.
        constexpr long long kBinomial[kMaxOrder + 1][kMaxOrder + 1] = {
            {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};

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
            const void *shapeToken(const Primitive &primitive) const override { return whole_->shapeToken(primitive); }
            std::optional<bool> isTranslatedValid(const void *token, const Vec3 &start) const override
            {
                return whole_->isTranslatedValid(token, start);
            }

        private:
            const PrimitiveValidityChecker *whole_;
        };
    }  // namespace

    struct LatticePlanner::Search
    {
        struct Node
        {
            Node(const FlatState &state, const Key &k, double cost, double heuristic, int from, int input, double time,
                 bool exactHeuristic, double leastTime)
              : s(state)
              , key(k)
              , g(cost)
              , h(heuristic)
              , parent(from)
              , control(input)
              , closed(false)
              , shape(-1)
              , t(time)
              , exact(exactHeuristic)
              , version(0)
              , tMin(leastTime)
            {
            }
            FlatState s;
            Key key;
            double g;
            double h;
            int parent;
            int control;
            bool closed;
            int shape;             // its first child in shapeChildren once expanded (-1: none)
            double t;              // time along the best path found so far (the hierarchical heuristic uses it)
            bool exact;            // h is the heuristic, not yet only its quick lower bound (see `lazy`)
            unsigned int version;  // of the open list's checked entry that is current (older ones are stale)
            double tMin;           // the least duration to the goal's box (the lazy heuristic's quick bound / rho)
        };

        Search(const ob::SpaceInformationPtr &spaceInformation, ControlSet u, Lqmt l)
          : si(spaceInformation), U(std::move(u)), lqmt(std::move(l))
        {
        }
        ~Search()
        {
            for (ob::State *s : omplStates)
                si->freeState(s);
        }
        Search(const Search &) = delete;
        Search &operator=(const Search &) = delete;

        ob::SpaceInformationPtr si;
        std::vector<ob::State *> omplStates;  // the nodes as OMPL states, for getPlannerData()

        ControlSet U;
        Lqmt lqmt;
        std::vector<Node> nodes;
        /// The nodes by key: open addressing over node ids, the keys kept once, in the nodes (a
        /// std::unordered_map would allocate a node per state and copy its 13-word key into it).
        detail::HashIndex index;
        int find(const Key &key, std::uint64_t hash) const
        {
            return index.find(hash, [&](int id) { return nodes[static_cast<std::size_t>(id)].key == key; });
        }
        bool anchored = true;  // start on the lattice: key without the step count

        /// What a child primitive's validity owes to the parent's derivatives and the input alone.
        /// On an anchored lattice the derivatives' coordinates fix them (up to rounding), so the
        /// children of every state with the same coordinates share these (the limits and the shape
        /// of the bounding box) whatever its position: computed once, looked up per expansion.
        struct ShapeChild
        {
            bool withinLimits;
            std::array<float, 3> lo, hi;  ///< the bounding box of p(t) - p(0), rounded outwards
            FlatState end;                ///< the end state from position 0
            /// the checker's shapeToken(), asked for when the child is first checked
            const void *token = nullptr;
            bool tokenAsked = false;
            /// the shape of the child's own children (its derivatives' key), once looked up: -2 not
            /// yet, -1 none (the cache is full)
            int next = kShapeUnknown;
        };
        std::unordered_map<Key, std::size_t, KeyHash> shapes;  ///< derivative coordinates -> first child
        std::vector<ShapeChild> shapeChildren;                 ///< |U| per shape, in the order of U
        // goal
        const ob::GoalRegion *region = nullptr;
        bool hasGoalState = false;
        bool goalSubclass = false;  ///< the GoalState is of a derived type: its isSatisfied() applies too
        FlatState goal;
        double radius = 0.0;
        int closest = 0;
        double closestDistance = std::numeric_limits<double>::infinity();
        std::optional<Trajectory> prior;             // the lower-order plan of hierarchical mode
        std::array<unsigned long long, 4> pruned{};  ///< successors pruned, by Verdict
    };

    LatticePlanner::LatticePlanner(const ob::SpaceInformationPtr &si)
      : ob::Planner(si, "LatticePlanner")
      , tau_(kDefaultTau)
      , uSamples_(kDefaultSamples)
      , rho_(kDefaultRho)
      , epsilon_(1.0)
      , goalVelocityTolerance_(std::numeric_limits<double>::infinity())
      , goalAccelerationTolerance_(std::numeric_limits<double>::infinity())
      , maxExpansions_(kDefaultMaxExpansions)
      , maxStates_(kDefaultMaxStates)
      , hierarchicalPatience_(kDefaultHierarchicalPatience)
      , bestCost_(std::numeric_limits<double>::infinity())
    {
        specs_.approximateSolutions = true;
        specs_.optimizingPaths = false;
        specs_.directed = true;
        specs_.provingSolutionNonExistence = false;

        const ob::StateSpace *space = si->getStateSpace().get();
        dim_ = flatDimensionOf(space);
        if (dim_ == 0)
            throw ompl::Exception(
                getName(), "needs a FlatStateSpace or a 2-D/3-D RealVectorStateSpace, got '" + space->getName() + "'");
        const FlatLimits defaults;
        limits_ = {0.0, defaults.velocity, defaults.acceleration, defaults.jerk};
        if (const auto *flat = dynamic_cast<const FlatStateSpace *>(space))
        {
            order_ = flat->getOrder();
            limits_ = {0.0, flat->getLimits().velocity, flat->getLimits().acceleration, flat->getLimits().jerk};
            limitNorm_ = flat->getLimits().norm;
        }

        declareCount(*this, "order", &LatticePlanner::setOrder, &LatticePlanner::getOrder, "1:4");
        declareParam<double>("tau", this, &LatticePlanner::setTau, &LatticePlanner::getTau, "0.01:0.01:10.0");
        declareParam<double>("u_max", this, &LatticePlanner::setUMax, &LatticePlanner::getUMax, "0.1:0.1:1000.0");
        declareParam<double>("u_max_z", this, &LatticePlanner::setUMaxZ, &LatticePlanner::getUMaxZ, "0.1:0.1:1000.0");
        declareCount(*this, "u_samples", &LatticePlanner::setUSamples, &LatticePlanner::getUSamples, "1:10");
        declareParam<double>("rho", this, &LatticePlanner::setRho, &LatticePlanner::getRho, "0.0:1.0:100000.0");
        declareParam<double>("epsilon", this, &LatticePlanner::setEpsilon, &LatticePlanner::getEpsilon, "0.0:0.5:10.0");
        declareParam<double>("v_max", this, &LatticePlanner::setVMax, &LatticePlanner::getVMax, "0.1:0.1:100.0");
        declareParam<double>("a_max", this, &LatticePlanner::setAMax, &LatticePlanner::getAMax, "0.1:0.1:100.0");
        declareParam<double>("j_max", this, &LatticePlanner::setJMax, &LatticePlanner::getJMax, "0.1:0.1:1000.0");
        declareLimit(*this, "thrust_min", &LatticePlanner::setThrustMin, &LatticePlanner::getThrustMin,
                     "0.0:0.5:100.0");
        declareLimit(*this, "thrust_max", &LatticePlanner::setThrustMax, &LatticePlanner::getThrustMax,
                     "0.5:0.5:100.0");
        declareLimit(*this, "tilt_max", &LatticePlanner::setTiltMax, &LatticePlanner::getTiltMax, "1.0:1.0:180.0");
        declareLimit(*this, "body_rate_max", &LatticePlanner::setBodyRateMax, &LatticePlanner::getBodyRateMax,
                     "0.1:0.1:100.0");
        declareParam<int>("limit_norm", this, &LatticePlanner::setLimitNorm, &LatticePlanner::getLimitNorm, "0,2");
        declareParam<double>("goal_velocity_tolerance", this, &LatticePlanner::setGoalVelocityTolerance,
                             &LatticePlanner::getGoalVelocityTolerance, "0.0:0.1:100.0");
        declareParam<double>("goal_acceleration_tolerance", this, &LatticePlanner::setGoalAccelerationTolerance,
                             &LatticePlanner::getGoalAccelerationTolerance, "0.0:0.1:100.0");
        declareParam<int>("goal_position_norm", this, &LatticePlanner::setGoalPositionNorm,
                          &LatticePlanner::getGoalPositionNorm, "0,2");
        declareParam<bool>("hierarchical", this, &LatticePlanner::setHierarchical, &LatticePlanner::isHierarchical,
                           "0,1");
        declareParam<double>("hierarchical_patience", this, &LatticePlanner::setHierarchicalPatience,
                             &LatticePlanner::getHierarchicalPatience, "0.0:1.0:1000.0");
        declareParam<bool>("geodesic_bound", this, &LatticePlanner::setGeodesicBound, &LatticePlanner::isGeodesicBound,
                           "0,1");
        declareCount(*this, "max_expansions", &LatticePlanner::setMaxExpansions, &LatticePlanner::getMaxExpansions,
                     "1:1000:100000000");
        declareCount(*this, "max_states", &LatticePlanner::setMaxStates, &LatticePlanner::getMaxStates,
                     "1:1000:1000000000");
        declareCount(*this, "collision_samples", &LatticePlanner::setCollisionSamples,
                     &LatticePlanner::getCollisionSamples, "0:1:1000");
        declareParam<double>("path_resolution", this, &LatticePlanner::setPathResolution,
                             &LatticePlanner::getPathResolution, "0.0:0.01:1.0");

        addPlannerProgressProperty("expansions INTEGER", [this] { return std::to_string(expansions_.load()); });
        addPlannerProgressProperty("open states INTEGER", [this] { return std::to_string(openStates_.load()); });
        addPlannerProgressProperty("states INTEGER", [this] { return std::to_string(states_.load()); });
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

    void LatticePlanner::setOrder(unsigned int order)
    {
        detail::requireRange("order", order, 1, kMaxOrder);
        const auto *flat = dynamic_cast<const FlatStateSpace *>(si_->getStateSpace().get());
        const unsigned int spaceOrder = flat != nullptr ? flat->getOrder() : 1;
        if (order != spaceOrder)
            detail::fail("order", "the state space's order " + std::to_string(spaceOrder), order);
        order_ = order;
    }
    void LatticePlanner::setTau(double tau)
    {
        tau_ = detail::requirePositive("tau", tau);
        clear();
    }
    void LatticePlanner::setUMax(double uMax)
    {
        uMax_ = detail::requirePositive("u_max", uMax);
        clear();
    }
    double LatticePlanner::getUMax() const
    {
        return uMax_ ? *uMax_ : defaultUMax();
    }
    void LatticePlanner::setUMaxZ(double uMaxZ)
    {
        uMaxZ_ = detail::requirePositive("u_max_z", uMaxZ);
        clear();
    }
    double LatticePlanner::getUMaxZ() const
    {
        return uMaxZ_ ? *uMaxZ_ : getUMax();
    }
    void LatticePlanner::setUSamples(unsigned int n)
    {
        uSamples_ = detail::requireRange("u_samples", n, 1, 50);
        clear();
    }
    void LatticePlanner::setRho(double rho)
    {
        rho_ = detail::requireNonNegative("rho", rho);
        clear();
    }
    void LatticePlanner::setEpsilon(double epsilon)
    {
        detail::requireFinite("epsilon", epsilon);
        if (epsilon != 0.0 && epsilon < 1.0)
            detail::fail("epsilon", ">= 1, or 0 for Dijkstra", epsilon);
        epsilon_ = epsilon;
        clear();
    }
    void LatticePlanner::setVMax(double v)
    {
        limits_[1] = detail::requirePositive("v_max", v);
        clear();
    }
    void LatticePlanner::setAMax(double a)
    {
        limits_[2] = detail::requirePositive("a_max", a);
        clear();
    }
    void LatticePlanner::setJMax(double j)
    {
        limits_[3] = detail::requirePositive("j_max", j);
        clear();
    }
    void LatticePlanner::setThrustMin(double f)
    {
        thrustMin_ = detail::requireNonNegative("thrust_min", f);
        clear();
    }
    void LatticePlanner::setThrustMax(double f)
    {
        if (std::isnan(f) || f <= 0.0)
            detail::fail("thrust_max", "> 0 (infinity: unset)", f);
        thrustMax_ = f;
        clear();
    }
    void LatticePlanner::setTiltMax(double degrees)
    {
        if (!(degrees > 0.0 && (degrees <= 180.0 || std::isinf(degrees))))
            detail::fail("tilt_max", "in (0, 180] degrees (infinity: unset)", degrees);
        tiltMaxDeg_ = degrees;
        clear();
    }
    void LatticePlanner::setBodyRateMax(double rate)
    {
        if (std::isnan(rate) || rate <= 0.0)
            detail::fail("body_rate_max", "> 0 rad/s (infinity: unset)", rate);
        bodyRateMax_ = rate;
        clear();
    }
    bool LatticePlanner::flightLimited() const
    {
        return thrustMin_ > 0.0 || !std::isinf(thrustMax_) || !std::isinf(tiltMaxDeg_) || !std::isinf(bodyRateMax_);
    }
    void LatticePlanner::setLimitNorm(int norm)
    {
        if (norm != 0 && norm != 2)
            detail::fail("limit_norm", "0 (per axis) or 2 (Euclidean)", norm);
        limitNorm_ = norm == 0 ? LimitNorm::Infinity : LimitNorm::Euclidean;
        clear();
    }
    void LatticePlanner::setGoalVelocityTolerance(double tolerance)
    {
        if (std::isnan(tolerance) || tolerance < 0.0)
            detail::fail("goal_velocity_tolerance", ">= 0 (infinite: free)", tolerance);
        goalVelocityTolerance_ = tolerance;
        clear();
    }
    void LatticePlanner::setGoalAccelerationTolerance(double tolerance)
    {
        if (std::isnan(tolerance) || tolerance < 0.0)
            detail::fail("goal_acceleration_tolerance", ">= 0 (infinite: free)", tolerance);
        goalAccelerationTolerance_ = tolerance;
        clear();
    }
    void LatticePlanner::setGoalPositionNorm(int norm)
    {
        if (norm != 0 && norm != 2)
            detail::fail("goal_position_norm", "0 (per axis) or 2 (Euclidean)", norm);
        goalPerAxis_ = norm == 0;
        clear();
    }
    void LatticePlanner::setHierarchical(bool on)
    {
        hierarchical_ = on;
        clear();
    }
    void LatticePlanner::setHierarchicalPatience(double patience)
    {
        if (std::isnan(patience) || patience < 0.0)
            detail::fail("hierarchical_patience", ">= 0 (0: keep the prior to the end)", patience);
        hierarchicalPatience_ = patience;
    }
    void LatticePlanner::setPriorTrajectory(std::optional<Trajectory> prior)
    {
        givenPrior_ = std::move(prior);
        clear();
    }
    void LatticePlanner::setGeodesicBound(bool on)
    {
        geodesicBound_ = on;
        clear();
    }

    struct LatticePlanner::HopCache
    {
        Vec3 goal, low, high;
        double radius;
        bool perAxis;
        const PrimitiveValidityChecker *checker;
        std::unique_ptr<detail::HopField> field;
    };

    const detail::HopField *LatticePlanner::hopFieldFor(const FlatState &goal, double radius)
    {
        const double scale = wholeChecker_ != nullptr ? wholeChecker_->freeSpaceScale() : 0.0;
        if (!(scale > 0.0))
            return nullptr;
        if (hopCache_ && hopCache_->goal == goal.p() && hopCache_->radius == radius &&
            hopCache_->perAxis == goalPerAxis_ && hopCache_->low == positionLow_ && hopCache_->high == positionHigh_ &&
            hopCache_->checker == wholeChecker_)
            return hopCache_->field.get();
        // voxels whose half diagonal is half the scale: a voxel is closed when an obstacle lies
        // within half the scale of its centre
        const double res = scale / std::sqrt(static_cast<double>(dim_));
        const PrimitiveValidityChecker *checker = wholeChecker_;
        auto cache = std::make_shared<HopCache>();
        cache->goal = goal.p();
        cache->low = positionLow_;
        cache->high = positionHigh_;
        cache->radius = radius;
        cache->perAxis = goalPerAxis_;
        cache->checker = checker;
        cache->field = std::make_unique<detail::HopField>(
            positionLow_, positionHigh_, dim_, res,
            [checker](const Vec3 &c, double r) { return checker->blocksCentre(c, r); }, goal.p(), radius, goalPerAxis_,
            kMaxHopVoxels);
        OMPL_DEBUG("%s: geodesic bound over %zu voxels of %g m, %zu closed", getName().c_str(), cache->field->voxels(),
                   cache->field->resolution(), cache->field->closedVoxels());
        hopCache_ = std::move(cache);
        return hopCache_->field.get();
    }

    void LatticePlanner::setMaxExpansions(unsigned int n)
    {
        if (n == 0)
            detail::fail("max_expansions", ">= 1", n);
        maxExpansions_ = n;
    }
    void LatticePlanner::setMaxStates(unsigned int n)
    {
        if (n == 0)
            detail::fail("max_states", ">= 1", n);
        maxStates_ = n;
    }
    void LatticePlanner::setCollisionSamples(unsigned int n)
    {
        collisionSamples_ = detail::requireRange("collision_samples", n, 0, kMaxCollisionSamples);
        clear();
    }
    void LatticePlanner::setPathResolution(double dt)
    {
        detail::requireNonNegative("path_resolution", dt);
        if (dt > 0.0 && dt < kMinPathResolution)
            detail::fail("path_resolution", "0 or >= " + std::to_string(kMinPathResolution) + " s", dt);
        pathResolution_ = dt;
    }

    double LatticePlanner::defaultUMax() const
    {
        // The input is the order-th derivative: bounded by its own limit where there is one, and
        // so that one step of tau along an axis moves the derivative below by at most its limit
        // (with the input's own limit alone, a jerk of 60 for 0.2 s moves the acceleration by 12,
        // beyond a limit of 10, and from rest every child breaks it).
        if (order_ == 1)
            return limits_[1];
        const double below = limits_[order_ - 1] / tau_;
        return order_ <= 3 ? std::min(limits_[order_], below) : below;
    }

    void LatticePlanner::setup()
    {
        ob::Planner::setup();
        // An input beyond the limit of the derivative it sets breaks that limit along every
        // primitive it drives: a lattice of such inputs can only be searched into "exhausted".
        static const char *const kInputNames[] = {"", "velocity", "acceleration", "jerk"};
        auto requireWithinLimit = [&](const char *name, double bound)
        {
            if (order_ <= 3 && bound > limits_[order_] * (1.0 + kLimitSlack))
                throw ompl::Exception(getName(), std::string(name) + " = " + shortNumber(bound) + " exceeds the " +
                                                     kInputNames[order_] + " limit " + shortNumber(limits_[order_]) +
                                                     " (the input of order " + std::to_string(order_) +
                                                     "): every primitive of such an input breaks it; lower " + name +
                                                     " or raise the limit");
        };
        if (!std::isinf(bodyRateMax_) && order_ < 3)
            throw ompl::Exception(getName(), "body_rate_max = " + shortNumber(bodyRateMax_) +
                                                 " needs order >= 3 (got " + std::to_string(order_) +
                                                 "): below jerk control the attitude jumps between primitives");
        if (thrustMin_ > thrustMax_)
            throw ompl::Exception(getName(), "thrust_min = " + shortNumber(thrustMin_) +
                                                 " exceeds thrust_max = " + shortNumber(thrustMax_));
        requireWithinLimit("u_max", getUMax());
        if (dim_ == 3)
            requireWithinLimit("u_max_z", getUMaxZ());
        if (const auto *csi = dynamic_cast<const oc::SpaceInformation *>(si_.get()))
        {
            const double step = csi->getPropagationStepSize();
            const double steps = std::round(tau_ / step);
            if (steps < 1.0 || std::abs(steps * step - tau_) > 1e-9 * tau_)
                throw ompl::Exception(getName(), "tau = " + shortNumber(tau_) +
                                                     " s is not a whole multiple of the propagation step size " +
                                                     shortNumber(step) + " s");
            // the returned controls must lie in the control space: its bounds hold the inputs
            if (const auto *rv = dynamic_cast<const oc::RealVectorControlSpace *>(csi->getControlSpace().get()))
            {
                const auto &b = rv->getBounds();
                for (unsigned int a = 0; a < dim_ && a < b.low.size(); ++a)
                {
                    const double u = a == 2 ? getUMaxZ() : getUMax();
                    if (b.low[a] > -u || b.high[a] < u)
                        throw ompl::Exception(getName(), "the control space's bounds [" + shortNumber(b.low[a]) + ", " +
                                                             shortNumber(b.high[a]) + "] on axis " + std::to_string(a) +
                                                             " do not hold the lattice's inputs +-" + shortNumber(u) +
                                                             " (" + (a == 2 ? "u_max_z" : "u_max") + ")");
                }
            }
            const unsigned int need = static_cast<unsigned int>(steps);
            if (csi->getMaxControlDuration() < need)
                throw ompl::Exception(getName(), "a primitive of tau = " + shortNumber(tau_) + " s takes " +
                                                     std::to_string(need) +
                                                     " propagation steps, beyond the SpaceInformation's maximum "
                                                     "control duration of " +
                                                     std::to_string(csi->getMaxControlDuration()) + " steps");
        }
    }

    void LatticePlanner::clear()
    {
        ob::Planner::clear();
        hopCache_.reset();
        trajectory_.reset();
        last_.reset();
        solved_ = false;
        expansions_ = 0;
        openStates_ = 0;
        states_ = 0;
        exhausted_ = false;
        bestCost_ = std::numeric_limits<double>::infinity();
    }

    bool LatticePlanner::withinLimits(const Primitive &p) const
    {
        for (unsigned int m = 1; m <= std::min(order_, 3u); ++m)
            if (p.maxMagnitude(m, limitNorm_) > limits_[m] * (1.0 + kLimitSlack))
                return false;
        if (!flightLimited())
            return true;
        // derivatives only, like the limits above: the shape cache holds the verdict
        if ((thrustMin_ > 0.0 || !std::isinf(thrustMax_)) && !withinThrust(p, thrustMin_, thrustMax_))
            return false;
        if (!std::isinf(tiltMaxDeg_) && !withinTilt(p, std::min(kPi, tiltMaxDeg_ * (kPi / 180.0))))
            return false;
        return std::isinf(bodyRateMax_) || withinBodyRate(p, bodyRateMax_);
    }

    bool LatticePlanner::startWithinLimits(const FlatState &s) const
    {
        for (unsigned int m = 1; m < order_; ++m)
        {
            const double mag = limitNorm_ == LimitNorm::Infinity ? s.d[m].cwiseAbs().maxCoeff() : s.d[m].norm();
            if (mag > limits_[m] * (1.0 + kLimitSlack))
                return false;
        }
        // Thrust and tilt of the start's acceleration, where the state holds one (order >= 3; below
        // it the first primitive sets the acceleration and its own check covers t = 0). The body
        // rate needs the jerk of a primitive: the first one's check covers it.
        if (order_ >= 3)
        {
            const Vec3 n = s.a() + Vec3(0.0, 0.0, kGravity);
            const double f = n.norm();
            if (f < thrustMin_ * (1.0 - kLimitSlack) || f > thrustMax_ * (1.0 + kLimitSlack))
                return false;
            if (!std::isinf(tiltMaxDeg_) && Flatness::tilt(s.a()) > tiltMaxDeg_ * (kPi / 180.0) * (1.0 + kLimitSlack))
                return false;
        }
        return true;
    }

    void LatticePlanner::cacheSpaceInformation()
    {
        // Looked up once per solve(), not per primitive: the hot path only reads these.
        flatSpace_ = dynamic_cast<const FlatStateSpace *>(si_->getStateSpace().get());
        wholeChecker_ = dynamic_cast<const PrimitiveValidityChecker *>(si_->getStateValidityChecker().get());
        // Both supported spaces are RealVectorStateSpaces whose first dim_ values are position.
        const auto &bounds = si_->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
        double extent = 0.0;
        for (unsigned int i = 0; i < dim_; ++i)
        {
            positionLow_[i] = bounds.low[i];
            positionHigh_[i] = bounds.high[i];
            extent += (bounds.high[i] - bounds.low[i]) * (bounds.high[i] - bounds.low[i]);
        }
        extent = std::sqrt(extent);
        sampleSpacing_ = si_->getStateValidityCheckingResolution() * extent;
    }

    double LatticePlanner::primitiveCost(const Vec3 &u) const
    {
        return (u.squaredNorm() + rho_) * tau_;
    }

    unsigned int LatticePlanner::samplesFor(const Primitive &p) const
    {
        if (collisionSamples_ > 0)
            return collisionSamples_;
        const double speed = order_ == 1 ? p.input().norm() : p.maxNorm(1);
        return std::max(1u, static_cast<unsigned int>(std::ceil(speed * p.duration() / sampleSpacing_)));
    }

    LatticePlanner::Verdict LatticePlanner::primitiveValid(const Primitive &p, ob::State *scratch,
                                                           bool insideBounds) const
    {
        // Position bounds exactly: the primitive's bounding box (per-axis extrema).
        if (!insideBounds)
        {
            Vec3 lo, hi;
            p.range(0, lo, hi);
            for (unsigned int i = 0; i < dim_; ++i)
                if (lo[i] < positionLow_[i] || hi[i] > positionHigh_[i])
                    return Verdict::OutOfBounds;
        }
        if (wholeChecker_ != nullptr)
            return wholeChecker_->isPrimitiveValid(p) ? Verdict::Valid : Verdict::Collides;
        const unsigned int n = samplesFor(p);
        for (unsigned int i = 1; i <= n; ++i)
        {
            const FlatState s = p.stateAt(p.duration() * i / n);
            if (flatSpace_ != nullptr)
                flatSpace_->setFlatState(scratch, s);
            else
                writeFlatState(si_->getStateSpace().get(), s, scratch);
            if (!si_->isValid(scratch))
                return Verdict::Collides;
        }
        return Verdict::Valid;
    }

    Trajectory LatticePlanner::trajectoryTo(const Search &search, int node) const
    {
        std::vector<int> chain;
        for (int i = node; search.nodes[i].parent >= 0; i = search.nodes[i].parent)
            chain.push_back(i);
        Trajectory traj(dim_, order_, search.nodes[0].s);
        for (auto it = chain.rbegin(); it != chain.rend(); ++it)
            traj.append(search.U[static_cast<std::size_t>(search.nodes[*it].control)], tau_);
        return traj;
    }

    ob::PlannerStatus LatticePlanner::finish(const Search &search, int node, bool exact)
    {
        trajectory_ = trajectoryTo(search, node);
        bestCost_ = search.nodes[node].g;
        ob::PathPtr path;
        if (auto csi = std::dynamic_pointer_cast<oc::SpaceInformation>(si_))
            path = std::make_shared<oc::PathControl>(trajectory_->toPathControl(csi));
        else
        {
            auto geometric = std::make_shared<ompl::geometric::PathGeometric>(si_);
            const ob::StateSpace *space = si_->getStateSpace().get();
            // the path owns (and frees) the states handed to it: written in place, not cloned, and
            // on a FlatStateSpace made in one allocation
            std::vector<ob::State *> &states = geometric->getStates();
            std::vector<unsigned int> counts;
            counts.reserve(trajectory_->primitives().size());
            std::size_t total = 1;
            for (const Primitive &p : trajectory_->primitives())
            {
                counts.push_back(pathResolution_ > 0.0
                                     ? static_cast<unsigned int>(std::ceil(p.duration() / pathResolution_))
                                     : samplesFor(p));
                total += counts.back();
            }
            if (flatSpace_ != nullptr)
                flatSpace_->allocStates(total, states);
            else
                for (std::size_t i = 0; i < total; ++i)
                    states.push_back(si_->allocState());
            std::size_t next = 0;
            auto write = [&](const FlatState &f)
            {
                if (flatSpace_ != nullptr)
                    flatSpace_->setFlatState(states[next++], f);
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
            path = geometric;
        }
        const double difference = exact ? 0.0 : search.closestDistance;
        pdef_->addSolutionPath(path, !exact, difference, getName());
        return exact ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::APPROXIMATE_SOLUTION;
    }

    std::optional<Trajectory> LatticePlanner::priorFor(const FlatState &start, const FlatState &goal, double radius,
                                                       const ob::PlannerTerminationCondition &ptc)
    {
        if (givenPrior_ && givenPrior_->dim() != dim_)
            throw ompl::Exception(getName(), "the prior trajectory's dimension differs from the space's");
        if (givenPrior_ && order_ >= 2)
            return givenPrior_;
        if (order_ < 2 || flatSpace_ == nullptr || epsilon_ == 0.0)
        {
            OMPL_WARN(
                "%s: hierarchical planning needs order >= 2 on a FlatStateSpace and epsilon > 0; planning "
                "with the plain heuristic",
                getName().c_str());
            return std::nullopt;
        }
        // the same problem one order lower, through the same obstacles and limits
        auto space = std::make_shared<FlatStateSpace>(dim_, order_ - 1,
                                                      FlatLimits{limits_[1], limits_[2], limits_[3], limitNorm_});
        space->setPositionBounds(positionLow_, positionHigh_);
        auto si = std::make_shared<ob::SpaceInformation>(space);
        if (wholeChecker_ != nullptr)
            si->setStateValidityChecker(std::make_shared<LowerOrderWholeChecker>(si, si_, wholeChecker_));
        else
            si->setStateValidityChecker(std::make_shared<LowerOrderChecker>(si, si_));
        si->setStateValidityCheckingResolution(si_->getStateValidityCheckingResolution());
        si->setup();
        FlatState s = start, g = goal;
        for (unsigned int m = order_ - 1; m < kMaxOrder; ++m)
            s.d[m] = g.d[m] = Vec3::Zero();
        LatticePlanner lower(si);
        lower.setTau(tau_);
        lower.setUSamples(uSamples_);
        lower.setRho(rho_);
        lower.setEpsilon(epsilon_);
        lower.setLimitNorm(getLimitNorm());
        lower.setGoalPositionNorm(getGoalPositionNorm());
        lower.setGoalVelocityTolerance(goalVelocityTolerance_);
        lower.setGoalAccelerationTolerance(goalAccelerationTolerance_);
        lower.setMaxExpansions(maxExpansions_);
        lower.setMaxStates(maxStates_);
        lower.setCollisionSamples(collisionSamples_);
        lower.setHierarchicalPatience(hierarchicalPatience_);  // documented to apply at every level
        lower.setGeodesicBound(geodesicBound_);
        lower.setHierarchical(order_ - 1 >= 2);  // a chain down to velocity control
        lower.setProblemDefinition(makeProblemDefinition(si, s, g, radius));
        lower.setup();
        const ob::PlannerStatus status = lower.solve(ptc);
        priorExpansions_ = lower.expansions() + lower.priorExpansions();
        if (status != ob::PlannerStatus::EXACT_SOLUTION || !lower.getTrajectory())
        {
            // (OMPL 1.5.2's asString() has no text for ABORT, our "lattice exhausted")
            OMPL_WARN("%s: the order-%u prior found no solution (%s); planning with the plain heuristic",
                      getName().c_str(), order_ - 1,
                      status == ob::PlannerStatus::ABORT ? "lattice exhausted" : status.asString().c_str());
            return std::nullopt;
        }
        OMPL_INFORM("%s: order-%u prior: duration %g s, cost %g, %llu expansions", getName().c_str(), order_ - 1,
                    lower.getTrajectory()->duration(), lower.getTrajectory()->cost(rho_), priorExpansions_.load());
        return lower.getTrajectory();
    }

    ob::PlannerStatus LatticePlanner::solve(const ob::PlannerTerminationCondition &ptc)
    {
        checkValidity();
        cacheSpaceInformation();
        if (solved_ && trajectory_)
        {
            // the same problem again: return the solution already found
            return finish(*last_, last_->closest, true);
        }
        const ob::Goal *goal = pdef_->getGoal().get();
        const auto *region = dynamic_cast<const ob::GoalRegion *>(goal);
        if (region == nullptr)
        {
            OMPL_ERROR("%s: unknown goal type (a GoalRegion or GoalState is needed)", getName().c_str());
            return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
        }
        const ob::StateSpace *space = si_->getStateSpace().get();

        // the first start state that is valid and within the limits (every solve() starts afresh)
        pis_.restart();
        const ob::State *startState = nullptr;
        while (const ob::State *s = pis_.nextStart())
        {
            const FlatState fs = readFlatState(space, s);
            bool finite = true;
            for (unsigned int m = 0; m < order_; ++m)
                finite = finite && fs.d[m].allFinite();
            if (finite && si_->satisfiesBounds(s) && si_->isValid(s) && startWithinLimits(fs))
            {
                startState = s;
                break;
            }
            OMPL_WARN("%s: skipping a start state that is out of bounds, invalid, not finite or beyond the limits",
                      getName().c_str());
        }
        if (startState == nullptr)
        {
            OMPL_ERROR("%s: no valid start state", getName().c_str());
            return ob::PlannerStatus::INVALID_START;
        }

        // the heuristic's duration bound: per-axis speed and acceleration limits that hold along
        // every primitive (the limits, and the input's bound for the derivative it sets)
        const Vec3 inputBound(getUMax(), getUMax(), getUMaxZ());
        const Vec3 speedBound = order_ == 1 ? Vec3(inputBound.cwiseMin(limits_[1])) : Vec3(Vec3::Constant(limits_[1]));
        const Vec3 accelerationBound =
            order_ == 2 ? Vec3(inputBound.cwiseMin(limits_[2])) : Vec3(Vec3::Constant(limits_[2]));
        auto search = std::make_unique<Search>(si_, ControlSet(dim_, getUMax(), uSamples_, getUMaxZ()),
                                               Lqmt(order_, rho_, speedBound, accelerationBound));
        search->region = region;
        if (const auto *gs = dynamic_cast<const ob::GoalState *>(goal))
        {
            const ob::State *g = gs->getState();
            search->goal = readFlatState(space, g);
            search->hasGoalState = true;
            search->goalSubclass = typeid(*gs) != typeid(ob::GoalState);
            search->radius = gs->getThreshold();
            bool finite = true;
            for (unsigned int m = 0; m < order_; ++m)
                finite = finite && search->goal.d[m].allFinite();
            if (!finite || !si_->satisfiesBounds(g) || !si_->isValid(g))
            {
                OMPL_ERROR("%s: the goal state is out of bounds, invalid or not finite", getName().c_str());
                return ob::PlannerStatus::INVALID_GOAL;
            }
        }

        const FlatState start = readFlatState(space, startState);
        // freed however solve() ends (misuse found below throws)
        const std::unique_ptr<ob::State, std::function<void(ob::State *)>> scratchOwner(
            si_->allocState(), [si = si_](ob::State *st) { si->freeState(st); });
        ob::State *scratch = scratchOwner.get();
        auto goalDistance = [&](const FlatState &s)
        {
            if (search->hasGoalState)
            {
                const Vec3 d = s.p() - search->goal.p();
                return goalPerAxis_ ? d.cwiseAbs().maxCoeff() : d.norm();
            }
            writeFlatState(space, s, scratch);
            return region->distanceGoal(scratch);
        };
        auto isGoal = [&](const FlatState &s)
        {
            if (!search->hasGoalState)
            {
                writeFlatState(space, s, scratch);
                return region->isSatisfied(scratch);
            }
            if (goalDistance(s) > search->radius)
                return false;
            if (order_ >= 2 && (s.v() - search->goal.v()).norm() > goalVelocityTolerance_)
                return false;
            if (order_ >= 3 && (s.a() - search->goal.a()).norm() > goalAccelerationTolerance_)
                return false;
            if (!search->goalSubclass)
                return true;
            // a GoalState subclass (e.g. FlatGoalRegion) has its own test too: both must hold, so
            // the goal set only shrinks and the heuristic to the ball stays admissible
            writeFlatState(space, s, scratch);
            return region->isSatisfied(scratch);
        };
        priorExpansions_ = 0;
        if (hierarchical_ && search->hasGoalState)
            search->prior = priorFor(start, search->goal, search->radius, ptc);
        // rho times the least duration to the goal's box (the ball lies in its box): a lower bound
        // on the plain heuristic below, and far cheaper to compute
        // With the geodesic bound, also the hop field's path length at the largest speed along a
        // primitive on any axis (the limits hold to kLimitSlack): either is a least duration.
        const detail::HopField *hops = geodesicBound_ && epsilon_ > 0.0 && search->hasGoalState
                                           ? hopFieldFor(search->goal, search->radius)
                                           : nullptr;
        double hopSpeed = 0.0;
        for (unsigned int a = 0; a < dim_; ++a)
            hopSpeed = std::max(hopSpeed, speedBound[a] * (1.0 + kLimitSlack));
        auto leastTime = [&](const FlatState &s)
        {
            const double t = search->lqmt.timeToBox(s, search->goal.p(), search->radius, goalPerAxis_ ? dim_ : 3);
            return hops != nullptr ? std::max(t, hops->lowerBound(s.p()) / hopSpeed) : t;
        };
        // the plain heuristic, given the least duration to the box of s
        auto plainHeuristic = [&](const FlatState &s, double tMin)
        {
            if (std::isinf(tMin))
                return tMin;  // no valid path reaches the goal from here (the geodesic bound)
            const double quick = rho_ * tMin;
            // admissible LQMT bound to the goal ball or box, target derivatives free; never below
            // the quick bound (the relaxed effort may be negative)
            if (goalPerAxis_)
                return std::max(quick, search->lqmt.costToBox(s, search->goal.p(), search->radius, dim_, tMin));
            return std::max(quick, search->lqmt.costToBall(s, search->goal.p(), search->radius, tMin));
        };
        auto heuristic = [&](const FlatState &s, double t)
        {
            if (!search->hasGoalState || epsilon_ == 0.0)
                return 0.0;
            if (search->prior && t < search->prior->duration())
            {
                // RA-L 2018 eq. 23-25: LQMT to the prior's state at t (its continuous derivatives
                // fixed), plus the prior's remaining time cost
                return search->lqmt.cost(s, search->prior->evaluate(t), order_ - 2) +
                       rho_ * (search->prior->duration() - t);
            }
            return plainHeuristic(s, leastTime(s));
        };

        // Lattice coordinates: derivative m has spacing du tau^{k-m} / (k-m)! per axis.
        const Vec3 du = search->U.step();
        std::array<Vec3, kMaxOrder> spacing;
        double fact = 1.0;
        for (unsigned int m = order_; m-- > 0;)
        {
            fact *= static_cast<double>(order_ - m);
            spacing[m] = du * std::pow(tau_, order_ - m) / fact;
        }
        Key startKey{};
        for (unsigned int m = 1; m < order_; ++m)
            for (unsigned int a = 0; a < dim_; ++a)
            {
                const double x = start.d[m][a] / spacing[m][a];
                if (std::abs(x - std::round(x)) > kOnLatticeTolerance * std::max(1.0, std::abs(x)))
                    search->anchored = false;
                else
                    startKey[m * 3 + a] = std::llround(x);
            }
        if (!search->anchored)
            startKey.fill(0);
        // A child's key is the parent's carried forward (I_m -> sum_{j=m}^{k-1} C(k-m, j-m) I_j per
        // axis, once per expansion) plus an offset of its input alone: z on every derivative, 1 on
        // the step count when not anchored. The hash's sum is linear, so the offset's share of it
        // is computed here once per input too.
        const std::size_t inputs = search->U.size();
        std::vector<double> inputCosts(inputs);
        for (std::size_t c = 0; c < inputs; ++c)
            inputCosts[c] = primitiveCost(search->U[c]);
        std::vector<Key> childOffsets(inputs, Key{});
        std::vector<std::uint64_t> childOffsetHashes(inputs);
        long long maxOffset = 0;
        for (std::size_t c = 0; c < inputs; ++c)
        {
            const Eigen::Vector3i &z = search->U.gridCoordinates(c);
            for (unsigned int m = 0; m < order_; ++m)
                for (unsigned int a = 0; a < dim_; ++a)
                {
                    childOffsets[c][m * 3 + a] = z[static_cast<int>(a)];
                    maxOffset = std::max(maxOffset, std::llabs(z[static_cast<int>(a)]));
                }
            childOffsets[c][kKeySize - 1] = search->anchored ? 0 : 1;
            childOffsetHashes[c] = detail::hashDelta(childOffsets[c].data(), kKeySize);
        }

        // The children's shape of a state (null when the search is not anchored or the cache is full).
        auto shapeOf = [&](const Key &key, const FlatState &s) -> int
        {
            if (!search->anchored)
                return -1;
            Key shapeKey = key;
            for (unsigned int a = 0; a < 3; ++a)
                shapeKey[a] = 0;  // the position's coordinates (the step count is 0 when anchored)
            const auto it = search->shapes.find(shapeKey);
            if (it != search->shapes.end())
                return static_cast<int>(it->second);
            if ((search->shapeChildren.size() + search->U.size()) * sizeof(Search::ShapeChild) > kMaxShapeCacheBytes)
                return -1;
            FlatState origin = s;
            origin.p().setZero();
            const std::size_t first = search->shapeChildren.size();
            for (std::size_t c = 0; c < search->U.size(); ++c)
            {
                const Primitive q(origin, search->U[c], tau_, order_, dim_);
                Search::ShapeChild child{withinLimits(q), {}, {}, q.end(), nullptr, false, kShapeUnknown};
                Vec3 lo, hi;
                q.range(0, lo, hi);
                for (unsigned int a = 0; a < 3; ++a)
                {
                    child.lo[a] = static_cast<float>(lo[a]);
                    if (static_cast<double>(child.lo[a]) > lo[a])
                        child.lo[a] = std::nextafter(child.lo[a], -std::numeric_limits<float>::infinity());
                    child.hi[a] = static_cast<float>(hi[a]);
                    if (static_cast<double>(child.hi[a]) < hi[a])
                        child.hi[a] = std::nextafter(child.hi[a], std::numeric_limits<float>::infinity());
                }
                search->shapeChildren.push_back(child);
            }
            search->shapes.emplace(shapeKey, first);
            return static_cast<int>(first);
        };

        // A candidate's check: translated through its shape's token when the checker has one (the
        // shape's work done once per search, not once per candidate), else the primitive in full.
        auto candidateValid = [&](const Search::Node &parent, int control, bool inside) -> Verdict
        {
            const std::size_t c = static_cast<std::size_t>(control);
            if (inside && wholeChecker_ != nullptr)
            {
                Search::ShapeChild &child = search->shapeChildren[static_cast<std::size_t>(parent.shape) + c];
                if (!child.tokenAsked)
                {
                    child.tokenAsked = true;
                    child.token = wholeChecker_->shapeToken(Primitive(parent.s, search->U[c], tau_, order_, dim_));
                }
                if (child.token != nullptr)
                    if (const std::optional<bool> answer = wholeChecker_->isTranslatedValid(child.token, parent.s.p()))
                        return *answer ? Verdict::Valid : Verdict::Collides;
            }
            return primitiveValid(Primitive(parent.s, search->U[c], tau_, order_, dim_), scratch, inside);
        };

        // A* expands each state once only when the heuristic is consistent. The LQMT bounds are
        // admissible but, each choosing its relaxation per state, not always consistent (on a
        // per-axis goal of EpsilonOneMatchesDijkstraWithGoalRegions A* that never re-opens returns
        // 34 against Dijkstra's 33), so at epsilon <= 1
        // without a prior a cheaper path to an expanded state re-opens it: the plan is then the
        // lattice optimum. (Inflated or prior-guided searches claim no optimality: no re-opening.)
        const bool reopen = epsilon_ <= 1.0 && !search->prior;
        // Lazy heuristic: with the plain heuristic a new state is queued under g + epsilon times the
        // quick bound, and its heuristic is computed when it first reaches the top (then it is
        // queued again, unless the two are equal). Entries leave in the order of (f, node) as they
        // would with the heuristic computed at once, but the states never reached (on the corridor
        // more than half) cost only the quick bound.
        const bool lazy = search->hasGoalState && epsilon_ > 0.0;
        // Lazy edges: on an anchored lattice without a prior, a child whose limits and box the
        // shape cache vouches for is queued unchecked, as a candidate (parent, input, g), its end
        // state from the cache; its collision check runs when the candidate reaches the top. A
        // state is expanded through its cheapest candidate that passes, so the expansions are those
        // of checking every child at once (up to ties), but the children never reached are never
        // checked (LatticePlanner.ChecksAChildOnlyWhenItReachesTheTop requires fewer than two checks
        // per expansion; checking each child when made takes about twice as many). A state's g is
        // that of its best checked path. (Dijkstra reaches nearly every state it makes: there lazy
        // edges would only queue more and cost more than checking children when made, so they are
        // off at epsilon 0.)
        const bool lazyEdges = !search->prior && epsilon_ > 0.0;
        struct Entry
        {
            double f;
            double g;  // the candidate's cost to come
            int node;
            int control;
            /// an unchecked candidate's parent, or a checked entry's version of the node when queued
            unsigned int link;
            bool candidate;
            bool exactKey;  // f holds the heuristic, not only its quick bound
            bool inside;    // the candidate's cached box lies within the position bounds
        };
        static_assert(sizeof(Entry) == 32, "one open-list entry in 32 bytes");
        struct EntryLess
        {
            bool operator()(const Entry &a, const Entry &b) const
            {
                return a.f < b.f || (a.f == b.f && a.node < b.node);
            }
        };
        // (reserved up front: growing it from empty copies the entries repeatedly)
        detail::OpenList<Entry, EntryLess> open(kReservedOpenEntries);
        auto queue = [&](int id)
        {
            auto &n = search->nodes[static_cast<std::size_t>(id)];
            open.push({n.g + epsilon_ * n.h, n.g, id, -1, ++n.version, false, n.exact, false});
        };
        // a new state (not queued): its heuristic at once, or only the quick bound (see `lazy`)
        auto addNode =
            [&](const FlatState &e, const Key &key, std::uint64_t hash, double g, int parent, int control, double t)
        {
            const bool quick = lazy && !search->prior;
            const double tMin = quick ? leastTime(e) : 0.0;
            const int id = static_cast<int>(search->nodes.size());
            search->nodes.emplace_back(e, key, g, quick ? rho_ * tMin : heuristic(e, t), parent, control, t, !quick,
                                       tMin);
            search->index.insert(hash, id);
            return id;
        };
        search->nodes.reserve(std::min<std::size_t>(maxStates_, kReservedStates));
        search->index.reserve(std::min<std::size_t>(maxStates_, kReservedStates));
        queue(addNode(start, startKey, detail::hashWords(startKey.data(), startKey.size()), 0.0, -1, -1, 0.0));
        search->closestDistance = goalDistance(start);
        expansions_ = 0;
        exhausted_ = false;
        for (auto &p : pruned_)
            p = 0;
        states_ = 1;
        bool full = false;  // max_states reached

        int found = -1;
        bool stopped = false;
        unsigned long long closestAt = 0;  // the expansion that found the state closest to the goal
        while (!open.empty())
        {
            if (ptc() || expansions_ >= maxExpansions_)
            {
                stopped = true;
                break;
            }
            if (search->prior && hierarchicalPatience_ > 0.0 &&
                static_cast<double>(expansions_.load() - closestAt) >=
                    std::max(kMinGuidedExpansions,
                             hierarchicalPatience_ * static_cast<double>(priorExpansions_.load())))
            {
                // The guided search has come no closer to the goal for too long: drop the prior,
                // keep the graph, and go on with the plain heuristic (every open state re-queued).
                OMPL_INFORM(
                    "%s: no state closer to the goal in the last %llu expansions guided by the prior: going on "
                    "with the plain heuristic",
                    getName().c_str(), expansions_.load() - closestAt);
                search->prior.reset();
                open.clear();
                for (std::size_t i = 0; i < search->nodes.size(); ++i)
                {
                    auto &n = search->nodes[i];
                    if (n.closed)
                        continue;
                    n.h = heuristic(n.s, n.t);
                    n.exact = true;
                    queue(static_cast<int>(i));
                }
                continue;
            }
            Entry top = open.top();
            if (std::isinf(top.f))
            {
                open.clear();  // every open state has an infinite bound: none leads to the goal
                break;
            }
            open.pop();
            const int current = top.node;
            auto &node = search->nodes[static_cast<std::size_t>(current)];
            const bool candidate = top.candidate;
            if (candidate ? top.g >= node.g || (node.closed && !reopen) : node.closed || top.link != node.version)
                continue;  // a path as cheap is checked, the state is expanded, or it was queued again since
            if (candidate)
            {
                // checked first: a candidate that fails costs no heuristic
                const int parentId = static_cast<int>(top.link);
                const auto &parent = search->nodes[static_cast<std::size_t>(parentId)];
                if (const Verdict v = candidateValid(parent, top.control, top.inside); v != Verdict::Valid)
                {
                    ++search->pruned[static_cast<std::size_t>(v)];
                    continue;
                }
                node.g = top.g;
                node.parent = parentId;
                node.control = top.control;
                node.t = parent.t + tau_;
                node.closed = false;  // (re-opened, when it was expanded: see `reopen`)
                ++node.version;       // its older checked entries are stale
            }
            if (!top.exactKey)
            {
                if (!node.exact)
                {
                    node.h = plainHeuristic(node.s, node.tMin);  // (only states made without a prior wait)
                    node.exact = true;
                }
                if (node.h > rho_ * node.tMin)
                {
                    queue(current);  // (a candidate that passed is now the node's checked entry)
                    continue;
                }
            }
            node.closed = true;
            const FlatState s = search->nodes[current].s;
            if (isGoal(s))
            {
                found = current;
                break;
            }
            ++expansions_;
            const double dist = goalDistance(s);
            if (dist < search->closestDistance)
            {
                search->closestDistance = dist;
                search->closest = current;
                closestAt = expansions_.load();
            }
            const Key key = search->nodes[current].key;
            const double g = search->nodes[current].g;
            // its shape: through the link from its parent's shape once that link is known (a
            // state's derivatives are its parent's moved by its input), else looked up by key
            const int parentId = search->nodes[current].parent;
            const int parentShape = parentId >= 0 ? search->nodes[static_cast<std::size_t>(parentId)].shape : -1;
            const std::size_t link =
                parentShape >= 0 ? static_cast<std::size_t>(parentShape + search->nodes[current].control) : 0;
            int shapeIndex = parentShape >= 0 ? search->shapeChildren[link].next : kShapeUnknown;
            if (shapeIndex == kShapeUnknown)
            {
                shapeIndex = shapeOf(key, s);
                if (parentShape >= 0)
                    search->shapeChildren[link].next = shapeIndex;  // (shapeOf may have moved the vector)
            }
            search->nodes[current].shape = shapeIndex;
            const Search::ShapeChild *shape =
                shapeIndex < 0 ? nullptr : &search->shapeChildren[static_cast<std::size_t>(shapeIndex)];
            // successor keys: I'_m = sum_{j=m}^{k-1} C(k-m, j-m) I_j + z (per axis), n' = n + 1
            Key carried{};
            long long maxCarried = 0;
            for (unsigned int m = 0; m < order_; ++m)
                for (unsigned int a = 0; a < dim_; ++a)
                {
                    long long v = 0;
                    for (unsigned int j = m; j < order_; ++j)
                        v += kBinomial[order_ - m][j - m] * key[j * 3 + a];
                    carried[m * 3 + a] = v;
                    maxCarried = std::max(maxCarried, std::llabs(v));
                }
            carried[kKeySize - 1] = key[kKeySize - 1];
            const bool mayOverflow = maxCarried > kMaxCoordinate - maxOffset;
            const std::uint64_t carriedHash = detail::hashSum(carried.data(), kKeySize);
            // a cached box from here lies within the bounds when it lies within these (the slack
            // covers the rounding of p + box against the box at p, and of these differences)
            Vec3 boxLow, boxHigh;
            for (unsigned int a = 0; a < dim_; ++a)
            {
                const double scale = 1.0 + std::abs(s.p()[a]);
                boxLow[a] = positionLow_[a] - s.p()[a] + kShapeBoxSlack * (scale + std::abs(positionLow_[a]));
                boxHigh[a] = positionHigh_[a] - s.p()[a] - kShapeBoxSlack * (scale + std::abs(positionHigh_[a]));
            }
            for (std::size_t c = 0; c < inputs; ++c)
            {
                if (c % kTerminationStride == 0 && c > 0 && ptc())
                {
                    stopped = true;
                    break;
                }
                if (shape != nullptr && !shape[c].withinLimits)
                {
                    ++search->pruned[static_cast<std::size_t>(Verdict::BeyondLimits)];
                    continue;
                }
                Key next;
                for (std::size_t i = 0; i < kKeySize; ++i)
                    next[i] = carried[i] + childOffsets[c][i];
                if (mayOverflow && std::any_of(next.begin(), next.end() - 1,
                                               [](long long v) { return std::llabs(v) > kMaxCoordinate; }))
                    continue;
                const std::uint64_t nextHash = detail::hashMix(carriedHash + childOffsetHashes[c]);
                const int known = search->find(next, nextHash);
                const double cost = inputCosts[c];
                if (known >= 0 && ((search->nodes[known].closed && !reopen) || search->nodes[known].g <= g + cost))
                    continue;
                bool inside = shape != nullptr;  // the cached box lies within the bounds
                for (unsigned int a = 0; inside && a < dim_; ++a)
                    inside = static_cast<double>(shape[c].lo[a]) >= boxLow[a] &&
                             static_cast<double>(shape[c].hi[a]) <= boxHigh[a];
                if (shape != nullptr && lazyEdges)
                {
                    int id = known;
                    if (id < 0)
                    {
                        if (search->nodes.size() >= maxStates_)
                        {
                            stopped = full = true;
                            break;
                        }
                        FlatState e = shape[c].end;
                        e.p() += s.p();
                        id = addNode(e, next, nextHash, std::numeric_limits<double>::infinity(), -1, -1,
                                     search->nodes[current].t + tau_);
                    }
                    const auto &n = search->nodes[static_cast<std::size_t>(id)];
                    open.push({g + cost + epsilon_ * n.h, g + cost, id, static_cast<int>(c),
                               static_cast<unsigned int>(current), true, n.exact, inside});
                    continue;
                }
                const Primitive p(s, search->U[c], tau_, order_, dim_);
                if (shape == nullptr && !withinLimits(p))
                {
                    ++search->pruned[static_cast<std::size_t>(Verdict::BeyondLimits)];
                    continue;
                }
                if (const Verdict v = primitiveValid(p, scratch, inside); v != Verdict::Valid)
                {
                    ++search->pruned[static_cast<std::size_t>(v)];
                    continue;
                }
                if (known >= 0)
                {
                    auto &n = search->nodes[known];
                    n.g = g + cost;
                    n.parent = current;
                    n.control = static_cast<int>(c);
                    n.t = search->nodes[current].t + tau_;
                    n.closed = false;  // (re-opened, when it was expanded: see `reopen`)
                    if (search->prior)
                    {
                        n.h = heuristic(n.s, n.t);  // it depends on the time
                        n.exact = true;
                    }
                    queue(known);
                }
                else
                {
                    if (search->nodes.size() >= maxStates_)
                    {
                        stopped = full = true;
                        break;
                    }
                    queue(addNode(p.end(), next, nextHash, g + cost, current, static_cast<int>(c),
                                  search->nodes[current].t + tau_));
                }
            }
            openStates_ = open.size();
            states_ = search->nodes.size();
            for (std::size_t v = 1; v < pruned_.size(); ++v)
                pruned_[v] = search->pruned[v];
            if (stopped)
                break;
        }
        if (full)
            OMPL_WARN("%s: max_states (%u) reached: the search stops", getName().c_str(), maxStates_);

        ob::PlannerStatus status;
        if (found >= 0)
        {
            search->closest = found;
            search->closestDistance = 0.0;
            status = finish(*search, found, true);
            solved_ = true;
            OMPL_INFORM("%s: solution of cost %g after %llu expansions (%zu states)", getName().c_str(),
                        search->nodes[found].g, expansions_.load(), search->nodes.size());
        }
        else if (!stopped)
        {
            exhausted_ = true;
            for (std::size_t v = 1; v < pruned_.size(); ++v)
                pruned_[v] = search->pruned[v];
            OMPL_WARN(
                "%s: no solution on this lattice: the search graph is exhausted after %llu expansions "
                "(successors pruned: %llu beyond the limits, %llu outside the bounds, %llu in collision)",
                getName().c_str(), expansions_.load(), prunedBeyondLimits(), prunedOutOfBounds(), prunedInCollision());
            status = ob::PlannerStatus::ABORT;
        }
        else if (search->closest > 0)
        {
            status = finish(*search, search->closest, false);
            OMPL_INFORM("%s: stopped after %llu expansions; approximate solution %g from the goal", getName().c_str(),
                        expansions_.load(), search->closestDistance);
        }
        else
            status = ob::PlannerStatus::TIMEOUT;
        last_ = std::move(search);
        return status;
    }

    void LatticePlanner::getPlannerData(ob::PlannerData &data) const
    {
        ob::Planner::getPlannerData(data);
        if (!last_)
            return;
        const ob::StateSpace *space = si_->getStateSpace().get();
        // PlannerData keeps pointers to the states: they live until clear().
        auto &states = last_->omplStates;
        for (std::size_t i = states.size(); i < last_->nodes.size(); ++i)
        {
            ob::State *s = si_->allocState();
            writeFlatState(space, last_->nodes[i].s, s);
            states.push_back(s);
        }
        data.addStartVertex(ob::PlannerDataVertex(states[0]));
        for (std::size_t i = 1; i < last_->nodes.size(); ++i)
        {
            const auto &n = last_->nodes[i];
            if (n.parent < 0)
                continue;
            const double cost = primitiveCost(last_->U[static_cast<std::size_t>(n.control)]);
            data.addEdge(ob::PlannerDataVertex(states[static_cast<std::size_t>(n.parent)]),
                         ob::PlannerDataVertex(states[i]), ob::PlannerDataEdge(), ob::Cost(cost));
        }
    }

    ob::PlannerPtr allocLatticePlanner(const ob::SpaceInformationPtr &si)
    {
        return std::make_shared<LatticePlanner>(si);
    }
}  // namespace flatlattice
