/// @file LatticeSearch.h
/// @brief The A* search over the lattice of motion primitives behind LatticePlanner (internal header).
#pragma once

#include "core/HashIndex.h"
#include "flatlattice/core/ControlSet.h"
#include "flatlattice/core/Lqmt.h"
#include "flatlattice/core/Primitive.h"
#include "flatlattice/core/PrimitiveValidityChecker.h"
#include "flatlattice/core/Trajectory.h"
#include "flatlattice/planner/LatticePlannerSettings.h"
#include "planner/CheckAhead.h"
#include "planner/GoalShot.h"
#include "planner/OpenList.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/control/SpaceInformation.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

namespace flatlattice
{
    class FlatStateSpace;
    class PrimitiveValidityChecker;
}  // namespace flatlattice

namespace flatlattice::detail
{
    class HopField;

    /// Integer lattice coordinates: 4 derivatives x 3 axes, the yaw's, then the step count n.
    constexpr std::size_t kKeySize = kMaxOrder * 3 + 2;
    /// The yaw's coordinate in a key: (yaw - start yaw) / (yaw-rate step x tau) modulo the steps of
    /// a whole turn, 0 without yaw.
    constexpr std::size_t kYawSlot = kMaxOrder * 3;
    using LatticeKey = std::array<long long, kKeySize>;
    static_assert(kKeySize <= kHashWeights, "a weight per word of the key");

    /// A primitive's check, and why it fails (the index of the pruned counters).
    enum class Verdict : unsigned char
    {
        Valid,
        BeyondLimits,
        OutOfBounds,
        Collides
    };

    /// The checks a primitive of the search must pass: the dynamic and flight limits, the position
    /// bounds and the SpaceInformation's validity checker (whole primitives through
    /// PrimitiveValidityChecker when it offers that, else sampled states). Not thread-safe: it
    /// writes a scratch state.
    class PrimitiveChecks
    {
    public:
        PrimitiveChecks(const LatticePlannerSettings &settings, ompl::base::SpaceInformationPtr si, unsigned int dim);
        ~PrimitiveChecks();
        PrimitiveChecks(const PrimitiveChecks &) = delete;
        PrimitiveChecks &operator=(const PrimitiveChecks &) = delete;

        /// The limits along the primitive (exact extrema; the flight limits when set).
        bool withinLimits(const Primitive &p) const;
        /// Per axis, the limits of withinLimits() but the flight limits, under the per-axis
        /// (infinity) norm: there withinLimits() holds exactly when they hold on every axis and
        /// withinFlightLimits() holds.
        std::array<bool, 3> axesWithinLimits(const Primitive &p) const;
        /// The flight limits of withinLimits() (true when none are set).
        bool withinFlightLimits(const Primitive &p) const;
        /// The limits at a start state (and its thrust and tilt where it holds an acceleration, its
        /// heading where it holds a velocity).
        bool startWithinLimits(const FlatState &s) const;
        /// The heading constraint along the primitive (fov_half_angle; true when unset).
        bool withinHeading(const Primitive &p) const;
        /// The heading constraint, the position bounds (exactly, unless `insideBounds` says they
        /// are already known to hold), then the checker; with the SI's propagator (see control_), also `end`, the state
        /// the search keeps for the primitive's end, when given.
        Verdict check(const Primitive &p, bool insideBounds = false, const FlatState *end = nullptr) const;
        /// True when check() propagates with the SI's propagator and tests the end it is given.
        bool checksEnds() const { return control_ != nullptr; }
        /// States checked along p when the checker samples them (end included).
        unsigned int samplesFor(const Primitive &p) const;

        const PrimitiveValidityChecker *wholeChecker() const { return whole_; }
        /// The validity checker the checks were made with (held: a search outlives its SI's checker
        /// being replaced, and a resumed search must use the same one).
        const ompl::base::StateValidityCheckerPtr &checker() const { return checker_; }
        const FlatStateSpace *flatSpace() const { return flatSpace_; }
        const Vec3 &positionLow() const { return low_; }
        const Vec3 &positionHigh() const { return high_; }
        /// s written into the checks' scratch state (valid until the next call).
        ompl::base::State *scratchFor(const FlatState &s) const;

    private:
        const LatticePlannerSettings &settings_;
        ompl::base::SpaceInformationPtr si_;
        unsigned int dim_;
        const FlatStateSpace *flatSpace_;
        ompl::base::StateValidityCheckerPtr checker_;
        const PrimitiveValidityChecker *whole_;  ///< checker_ when it checks whole primitives
        double sampleSpacing_;                   ///< metres between collision samples
        Vec3 low_{Vec3::Zero()}, high_{Vec3::Zero()};
        ompl::base::State *scratch_;
        /// With a control::SpaceInformation and a plain state checker: the primitive is checked
        /// by the SI's own propagateWhileValid over tau (as PathControl::check() will), so the
        /// returned controls pass check() even where the propagator rounds differently.
        const ompl::control::SpaceInformation *control_ = nullptr;
        bool yawControl_ = false;  // the controls hold the yaw rate after the input
        ompl::control::Control *input_ = nullptr;
        ompl::base::State *propagated_ = nullptr;
        unsigned int steps_ = 0;
    };

    /// The goal of a search: a GoalState's ball or box (with velocity and acceleration
    /// tolerances), or any GoalRegion tested with isSatisfied().
    struct SearchGoal
    {
        const ompl::base::GoalRegion *region = nullptr;
        bool hasGoalState = false;
        bool subclass = false;  ///< the GoalState is of a derived type: its isSatisfied() applies too
        FlatState state;
        double radius = 0.0;
        /// A FlatGoalRegion's yaw tolerance (+infinity: the yaw is free); its yaw is state.yaw.
        double yawTolerance = std::numeric_limits<double>::infinity();
        /// The GoalState is a FlatGoalRegion, whose own test is known: the velocity and
        /// acceleration tolerances below (the tighter of its own and the planner's), which
        /// analytic expansion aims at
        bool flatRegion = false;
        double velocityTolerance = std::numeric_limits<double>::infinity();
        double accelerationTolerance = std::numeric_limits<double>::infinity();
    };

    /// How LatticeSearch::run() ends.
    enum class SearchOutcome : int
    {
        Found,      ///< a goal state was reached: found()
        Exhausted,  ///< no open state leads to the goal: no solution on this lattice
        Stopped,    ///< the termination condition or max_expansions
        Full,       ///< max_states
        Paused      ///< the expansions setPauseAt() set: run() goes on from here (nothing adopted)
    };

    /// Counters the planner's progress properties read while a search runs.
    struct SearchProgress
    {
        std::atomic<unsigned long long> expansions{0};
        std::atomic<unsigned long long> openStates{0};
        std::atomic<unsigned long long> states{0};
        std::array<std::atomic<unsigned long long>, 4> pruned{};  ///< by Verdict (0 unused)
        void reset();
    };

    /// @brief A* with inflation over the primitive lattice (LatticePlanner's search).
    ///
    /// start() places the start state; run() searches until a goal state is expanded, the graph
    /// is exhausted, or the termination condition, max_expansions or max_states stops it. A
    /// stopped search can run() again and continues where it stopped.
    class LatticeSearch
    {
    public:
        struct Node
        {
            Node(const FlatState &state, const LatticeKey &k, double cost, double heuristic, int from, int input,
                 double time, bool exactHeuristic, double leastTime)
              : s(state)
              , key(k)
              , g(cost)
              , h(heuristic)
              , parent(from)
              , control(input)
              , closed(false)
              , inconsistent(false)
              , shape(-1)
              , t(time)
              , exact(exactHeuristic)
              , version(0)
              , tMin(leastTime)
            {
            }
            FlatState s;
            LatticeKey key;
            double g;
            double h;
            int parent;
            int control;
            bool closed;
            bool inconsistent;     // on the anytime round's inconsistent list (see deferImproved_)
            int shape;             // its first child in shapeChildren_ once expanded (-1: none)
            double t;              // time along the best path found so far (the hierarchical heuristic uses it)
            bool exact;            // h is the heuristic, not yet only its quick lower bound (see lazy_)
            unsigned int version;  // of the open list's checked entry that is current (older ones are stale)
            double tMin;           // the least duration to the goal's box (the lazy heuristic's quick bound / rho)
            /// once expanded, its children's hash sum before their input's offset (see carry())
            std::uint64_t carriedHash = 0;
        };

        using Outcome = SearchOutcome;

        /// The search's settings, checks, goal and progress counters must outlive it.
        LatticeSearch(const LatticePlannerSettings &settings, ompl::base::SpaceInformationPtr si, unsigned int dim,
                      ControlSet inputs, Lqmt lqmt, SearchGoal goal, SearchProgress &progress);
        ~LatticeSearch();
        LatticeSearch(const LatticeSearch &) = delete;
        LatticeSearch &operator=(const LatticeSearch &) = delete;

        /// Guide the search with a lower-order plan (RA-L 2018, section V) that took `expansions`
        /// to find (the measure of hierarchical_patience); before start().
        void setPrior(std::optional<Trajectory> prior, unsigned long long expansions)
        {
            prior_ = std::move(prior);
            priorExpansions_ = expansions;
        }
        /// The geodesic bound's grid (null: none); before start().
        void setHopField(const HopField *hops) { hops_ = hops; }
        /// Called with each solution of the anytime search (the goal node and the inflation it was
        /// found at); returning true ends the search there (found).
        void setSolutionCallback(std::function<bool(int, double)> onSolution) { onSolution_ = std::move(onSolution); }
        /// Places the start state (once).
        void start(const FlatState &s);
        /// run() returns Paused once `expansions` are made (before the next expansion), as a
        /// search taking turns with another does; a paused search runs on as though never paused.
        void setPauseAt(unsigned long long expansions) { pauseAt_ = expansions; }
        /// (anytime) The cost a solution must undercut, a solution of that cost being known
        /// elsewhere: the search runs as though it held one (its rounds end, and entries are
        /// pruned, at the bound); a search that finds none cheaper ends Exhausted. Before run() or
        /// between its calls (a paused search's entries are then judged against it from there).
        void setBound(double cost)
        {
            incumbent_ = cost;
            bounded_ = true;
        }
        /// A lower bound on the cost of every path from the start to the goal: the plain
        /// heuristic at the start (0 for a goal that is no GoalState); after start().
        double startBound() const;
        /// Searches on (see the class); expansions count across calls.
        Outcome run(const ompl::base::PlannerTerminationCondition &ptc);

        const PrimitiveChecks &checks() const { return checks_; }
        const ControlSet &inputs() const { return U_; }
        /// (|u|^2 + w^2 + rho) tau of a node's control c (Primitive::cost, without the primitive).
        double inputCost(int c) const
        {
            const std::size_t i = static_cast<std::size_t>(c);
            return i < inputCosts_.size() ? inputCosts_[i] : shotCosts_[i - inputCosts_.size()];
        }
        /// The input of a node's control c: an input of inputs(), or from c = inputs().size() on, a
        /// piece of an analytic expansion (tryShot).
        const Vec3 &input(int c) const
        {
            const std::size_t i = static_cast<std::size_t>(c);
            return i < U_.size() ? U_[i] : shotInputs_[i - U_.size()];
        }
        /// The yaw rate of a node's control c (see input()).
        double yawRate(int c) const
        {
            const std::size_t i = static_cast<std::size_t>(c);
            return i < U_.size() ? U_.yawRate(i) : shotYawRates_[i - U_.size()];
        }
        /// The pieces at the end of the path to a node that an analytic expansion made (0: the path
        /// lies on the lattice).
        unsigned int shotPieces(int node) const
        {
            unsigned int n = 0;
            for (int i = node; i >= 0 && nodes_[static_cast<std::size_t>(i)].control >= static_cast<int>(U_.size());
                 i = nodes_[static_cast<std::size_t>(i)].parent)
                ++n;
            return n;
        }
        const std::vector<Node, LargeAllocator<Node>> &nodes() const { return nodes_; }
        const FlatState &startState() const { return nodes_.front().s; }
        const SearchGoal &goal() const { return goal_; }
        /// Whether s satisfies the goal (position, and the velocity and acceleration it asks for).
        bool satisfiesGoal(const FlatState &s) const;
        bool hasPrior() const { return prior_.has_value(); }
        /// The goal state reached (-1: none yet); with `anytime`, the cheapest one so far.
        int found() const { return found_; }
        /// The inflation the search runs at now (the anytime search lowers it).
        double epsilon() const { return epsilon_; }
        /// True when the solution found is the lattice optimum (the anytime search at epsilon 1
        /// ran out of cheaper candidates).
        bool proven() const { return proven_; }
        /// The expanded state closest to the goal, and its distance (0 once one is reached).
        int closest() const { return closest_; }
        double closestDistance() const { return closestDistance_; }
        unsigned long long expansions() const { return expansions_; }
        /// The path of primitives from the start to a node.
        Trajectory trajectoryTo(int node) const;
        /// The nodes as OMPL states (made on first use, owned by the search), for getPlannerData().
        const std::vector<ompl::base::State *> &omplStates() const;

    private:
        /// What a child primitive's validity owes to the parent's derivatives and the input alone.
        /// The derivatives' coordinates fix them (up to rounding): on an anchored lattice alone,
        /// and from a start off the lattice with the step count (the start's derivatives, carried
        /// n steps without input, plus the lattice's part, linear in the coordinates). So the
        /// children of every state with the same key but for the position and yaw share these (the
        /// limits and the shape of the bounding box): computed once, looked up per expansion.
        struct ShapeChild
        {
            bool withinLimits;
            std::array<float, 3> lo, hi;  ///< the bounding box of p(t) - p(0), rounded outwards
            FlatState end;                ///< the end state from position 0 and yaw 0
            /// the checker's shapeToken(), asked for when the child is first checked
            ShapeToken token = nullptr;
            bool tokenAsked = false;
            /// the shape of the child's own children (its derivatives' key), once looked up: -2 not
            /// yet, -1 none (the cache is full)
            int next = -2;
        };
        struct KeyHash
        {
            std::size_t operator()(const LatticeKey &k) const
            {
                return static_cast<std::size_t>(hashWords(k.data(), k.size()));
            }
        };
        /// An open-list entry: a checked state, or an unchecked candidate edge (parent, input, g).
        /// A candidate's child is a state only once some candidate of it has passed its check
        /// (until then it is found by key when its candidates leave the list).
        struct Entry
        {
            double f;
            double g;  // the candidate's cost to come
            double h;  // the heuristic (or its quick bound) f holds
            /// the entry's state; for a candidate, its parent (the order among equal f)
            int node;
            int control;
            /// an unchecked candidate's parent, or a checked entry's version of the node when queued
            unsigned int link;
            bool candidate;
            bool exactKey;  // f holds the heuristic, not only its quick bound
            bool inside;    // the candidate's cached box lies within the position bounds
            /// the candidate's slot in ahead_ (its check may run ahead), or CheckAhead::kNoSlot
            std::uint32_t slot = CheckAhead::kNoSlot;
        };
        struct EntryLess
        {
            bool operator()(const Entry &a, const Entry &b) const
            {
                return a.f < b.f || (a.f == b.f && a.node < b.node);
            }
        };
        enum class Step
        {
            Continue,
            Stopped,
            Full
        };

        int find(const LatticeKey &key, std::uint64_t hash) const;
        /// The distance to the goal's position (a GoalState's norm), without the yaw.
        double positionDistance(const FlatState &s) const;
        /// How far s is from the goal: positionDistance() plus the yaw's gap where the goal asks
        /// for a yaw (a GoalState), or the region's distanceGoal().
        double goalDistance(const FlatState &s) const;
        bool isGoal(const FlatState &s) const;
        /// The least duration to the goal's box from s (and the geodesic bound's, when set).
        double leastTime(const FlatState &s) const;
        /// The plain heuristic, given the least duration to the box of s.
        double plainHeuristic(const FlatState &s, double tMin) const;
        /// How far the yaw is from the goal's tolerance (0 within it).
        double yawGap(const FlatState &s) const;
        /// The heuristic at s reached at time t (the prior's, while there is one).
        double heuristic(const FlatState &s, double t) const;
        /// The children's shape of a state (-1 when the cache is full).
        int shapeOf(const LatticeKey &key, const FlatState &s);
        /// A candidate's check: translated through its shape's token when the checker has one.
        Verdict candidateValid(const Node &parent, int control, bool inside, const FlatState &end);
        /// The shape token of a state's child (asked for on first use) for the child of `parent`.
        ShapeToken tokenOf(ShapeChild &child, const FlatState &parent, int control);
        /// Whether a lazy candidate's check may run ahead: no checker token exists (none returned so
        /// far, and none for this child's shape, asked for now when inside).
        bool aheadAllowed(int shapeIndex, const FlatState &parent, int control, bool inside);
        /// The whole-primitive check of a candidate (thread-safe: ahead_'s workers call it too).
        Verdict wholeVerdict(const FlatState &parent, int control, bool inside) const;
        void queue(int id);
        int addNode(const FlatState &e, const LatticeKey &key, std::uint64_t hash, double g, int parent, int control,
                    double t);
        /// True when the prior-guided search has come no closer to the goal for too long.
        bool priorStalled() const;
        /// Drops the prior: every open state re-queued under the plain heuristic.
        void dropPrior();
        /// The state an entry leaves the open list for, checked and closed, or -1 when the entry is
        /// stale, its candidate fails, or it was queued again under its full heuristic; kFullSettle
        /// when a candidate that passed would be a state beyond maxStates.
        int settle(const Entry &top);
        static constexpr int kFullSettle = -2;
        /// The lattice coordinates a state's children share before their input's offset (the
        /// binomial carry of its derivatives), their hash's sum and largest magnitude.
        std::uint64_t carry(const LatticeKey &key, LatticeKey &carried, long long &maxCarried) const;
        /// Child c's hash from its parent's carried hash sum and its yaw coordinate's wrap (yawWrap()).
        std::uint64_t childHash(std::uint64_t carriedHash, std::size_t c, long long wrap) const;
        /// Child c of the state whose carried coordinates are `carried`: its key (the yaw's
        /// coordinate wrapped into a whole turn) and the hash of that key, made from it.
        std::uint64_t childKey(const LatticeKey &carried, std::size_t c, LatticeKey &next) const;
        /// The multiple of a whole turn child c's yaw coordinate needs (|offset| < N; 0 without yaw),
        /// from its parent's key or carried coordinates (the yaw's is the same in both).
        long long yawWrap(const LatticeKey &carried, std::size_t c) const;
        /// Child c's state, from its parent's and the shape cache's end (as Primitive::end() makes it).
        FlatState childState(const Node &parent, std::size_t c) const;
        /// Generates and queues the successors of an expanded state.
        Step expand(int current, const ompl::base::PlannerTerminationCondition &ptc);
        /// The end of a lazy expansion (also one stopped early): its shot trial adopted (when
        /// posted), then its candidates queued.
        void queueExpanded(int current);
        void publishProgress();
        /// Analytic expansion from an expanded state: of the two cheapest shots (GoalShots::from)
        /// cheaper than the best solution or shot so far, the first whose pieces pass every check
        /// of a primitive and end in the goal is queued as a goal state under its cost, behind a
        /// chain of off-lattice states (in no index, never expanded).
        void tryShot(int current, const ompl::base::PlannerTerminationCondition &ptc);
        /// What a shot trial found: the shots from a state, in order, the first `checked` of them
        /// checked (the last of those the first valid one).
        struct ShotTrial
        {
            FlatState from;
            bool stopped = false;  ///< the termination condition held before the trial: none tried
            double below = 0.0;    ///< only shots cheaper than this
            double turn = 0.0;     ///< the yaw's turn to the goal's
            std::vector<Shot> shots;
            std::size_t checked = 0;
            std::vector<char> valid;
            std::vector<FlatState> ends;     ///< per checked shot, its last piece's end
            std::vector<Primitive> scratch;  ///< the pieces of the last shot checked
        };
        /// The trial of tryShot() from `current`, to run (the termination condition asked now).
        void prepareTrial(int current, ShotTrial &trial, const ompl::base::PlannerTerminationCondition &ptc) const;
        /// The shots and their checks (thread-safe: a worker of ahead_ may run it).
        void runTrial(ShotTrial &trial) const;
        /// Whether `shot` from `from` passes every check of a primitive, its end in `end`.
        bool shotValid(const FlatState &from, const Shot &shot, std::vector<Primitive> &pieces, FlatState &end) const;
        /// The rest of tryShot() on a trial: its first shot that is valid and ends in the goal (the
        /// shots past `checked` checked now) is queued.
        void adoptTrial(int current, ShotTrial &trial);
        /// With ahead_: the trial of the state being expanded, posted to its workers (the search
        /// goes on with the expansion), and its adoption once expand() has made the children and
        /// before it queues any, as though tryShot() had run before the expansion.
        void postShots(int current, const ompl::base::PlannerTerminationCondition &ptc);
        void finishShots(int current);
        /// Before the search returns stopped or full without a solution: the cheapest shot queued,
        /// a path that passes every check and ends in the goal, becomes the solution (as the best
        /// solution so far of a stopped anytime search, without the epsilon bound).
        void adoptShot();
        /// The anytime search's next round: epsilon lowered, every open entry re-keyed, the
        /// inconsistent states queued.
        void lowerEpsilon();
        /// Lists an expanded state whose cost to come fell (once per round).
        void markInconsistent(int id);
        /// The nodes from `node` back to the start's child, through the parents as they are now.
        void chainTo(int node, std::vector<int> &chain) const;
        /// The cost of the path from the start to `node` through the parents as they are now.
        double pathCost(int node);

        const LatticePlannerSettings &settings_;
        ompl::base::SpaceInformationPtr si_;
        unsigned int dim_;
        PrimitiveChecks checks_;
        ControlSet U_;
        Lqmt lqmt_;
        SearchGoal goal_;
        SearchProgress &progress_;
        std::optional<Trajectory> prior_;
        unsigned long long priorExpansions_ = 0;
        const HopField *hops_ = nullptr;
        double hopSpeed_ = 0.0;

        std::vector<Node, LargeAllocator<Node>> nodes_;
        /// The nodes by key: open addressing over node ids, the keys kept once, in the nodes (a
        /// std::unordered_map would allocate a node per state and copy its 13-word key into it).
        HashIndex index_;
        bool anchored_ = true;                  // start on the lattice: key without the step count
        bool yawGoal_ = false;                  // the goal asks for a yaw and the inputs turn it
        bool tokensAllowed_ = false;            // a checker's shape tokens may answer for candidates
        long long yawTurn_ = 0;                 // the yaw's coordinates in a whole turn (0 without yaw)
        std::vector<long long> childYawWraps_;  // per input, the multiple of yawTurn_ its child's yaw needs
        std::unordered_map<LatticeKey, std::size_t, KeyHash> shapes_;  ///< derivative coordinates -> first child
        using ShapeChildren = std::vector<ShapeChild, LargeAllocator<ShapeChild>>;
        /// The thread's spare shape cache: the largest room a search of this thread left, which the
        /// next one takes (a cache's pages then fault once per thread, not once per search); null
        /// once the thread's spare is destroyed (at the thread's or the program's exit).
        static ShapeChildren *spareShapeChildren();
        ShapeChildren shapeChildren_;  ///< |U| per shape, in the order of U
        OpenList<Entry, EntryLess> open_;
        // per input, fixed at start()
        std::vector<double> inputCosts_;
        /// Per axis, the inputs' distinct values; per input, the index of its value on each axis.
        /// With the per-axis (infinity) norm, a child's limits, box and end factor by axis, so
        /// shapeOf() builds one primitive per value rather than one per input (5 against 125 for
        /// 5 values per axis).
        std::array<std::vector<double>, 3> axisInputs_;
        std::vector<std::array<unsigned int, 3>> inputAxes_;
        bool axisShapes_ = false;
        /// shapeOf()'s scratch: per axis and value, its limits' verdict, box and end derivatives
        struct AxisChild
        {
            bool withinLimits;
            double lo, hi;
            std::array<double, kMaxOrder> end;
        };
        std::array<std::vector<AxisChild>, 3> axisChildren_;
        std::vector<LatticeKey> childOffsets_;
        std::vector<std::uint64_t> childOffsetHashes_;
        std::vector<std::uint64_t> childHashes_;  ///< expand()'s scratch: the children's hashes
        /// With `threads` > 1 and a whole-primitive checker without shape tokens: the candidates'
        /// checks, run ahead on the other threads while run() runs (null: none)
        std::unique_ptr<CheckAhead> ahead_;
        bool tokensSeen_ = false;  ///< the checker returned a shape token: nothing more runs ahead
        bool aheadOn_ = false;     ///< checks run ahead from this expansion on (kAheadAfter, kAheadAfterCollisions)
        std::vector<std::pair<double, CheckAhead::Item>> aheadItems_;  ///< expand()'s scratch, by f
        std::vector<Entry> expandEntries_;  ///< expand()'s scratch: its lazy candidates, to queue
        long long maxOffset_ = 0;
        bool reopen_ = false;
        /// (anytime, inflated rounds) an expanded state reached more cheaply is updated and listed
        /// in inconsistent_, queued again by the next round, instead of re-opened now
        bool deferImproved_ = false;
        std::vector<int> inconsistent_;
        bool guided_ = false;           ///< a prior guided the search (no optimality claimed)
        std::vector<int> pathScratch_;  ///< pathCost()'s
        bool lazy_ = false;
        bool lazyEdges_ = false;
        bool shotsOn_ = false;  ///< analytic expansion (settings, a GoalState, epsilon > 1 at start())
        std::unique_ptr<GoalShots> shots_;
        std::vector<Vec3> shotInputs_;  ///< the accepted shots' pieces, controls from U_.size() on
        std::vector<double> shotYawRates_;
        std::vector<double> shotCosts_;
        ShotTrial shotTrial_;      ///< tryShot()'s, or the one posted
        bool shotPosted_ = false;  ///< shotTrial_ is posted to ahead_ and not yet adopted
        double bestShot_ = std::numeric_limits<double>::infinity();  ///< the cheapest shot queued
        int bestShotNode_ = -1;                                      ///< its goal state

        double epsilon_;    ///< the current inflation
        double incumbent_;  ///< the anytime search's best solution cost
        bool proven_ = false;
        std::function<bool(int, double)> onSolution_;
        int found_ = -1;
        int closest_ = 0;
        double closestDistance_;
        unsigned long long expansions_ = 0;
        unsigned long long pauseAt_ = std::numeric_limits<unsigned long long>::max();
        bool bounded_ = false;  ///< setBound(): incumbent_ holds a solution's cost found elsewhere
        /// (anytime) incumbent_ is a solution's cost, this search's or setBound()'s
        bool hasIncumbent() const { return found_ >= 0 || bounded_; }
        unsigned long long closestAt_ = 0;            // the expansion that found the state closest to the goal
        std::array<unsigned long long, 4> pruned_{};  ///< successors pruned, by Verdict
        mutable std::vector<ompl::base::State *> omplStates_;
    };
}  // namespace flatlattice::detail
