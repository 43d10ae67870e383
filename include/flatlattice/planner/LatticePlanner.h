/// @file LatticePlanner.h
/// @brief Motion-primitive A* (Liu et al., IROS 2017 and RA-L 2018) as an OMPL planner.
#pragma once

#include "flatlattice/core/ControlSet.h"
#include "flatlattice/core/Lqmt.h"
#include "flatlattice/core/Trajectory.h"
#include "flatlattice/planner/LatticePlannerSettings.h"

#include <ompl/base/Planner.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include <atomic>
#include <limits>
#include <memory>
#include <optional>

namespace flatlattice
{
    class FlatStateSpace;
    class PrimitiveValidityChecker;
    namespace detail
    {
        class HopField;
        class LatticeSearch;
        class PrimitiveChecks;
        struct ParameterContext;
        struct PlannerParameter;
        struct SearchGoal;
        struct SearchProgress;
        enum class SearchOutcome : int;
    }  // namespace detail

    /// @anchor LatticePlanner
    /// @brief Search-based planning over a lattice of motion primitives.
    ///
    /// Every state of the search holds position and its first k-1 derivatives; its successors apply
    /// each input of a ControlSet for tau seconds (Primitive). A primitive is kept when it respects
    /// the dynamic limits exactly (per axis or in the Euclidean norm; and the thrust, tilt and
    /// body-rate limits when set, FlightLimits.h), stays inside the position
    /// bounds (exact per-axis extrema, Primitive::range) and is collision-free: through
    /// the StateValidityChecker on states sampled along it (how many: the `collision_samples`
    /// parameter, or derived from the primitive's maximum speed and the SpaceInformation's
    /// validity-checking resolution), or through PrimitiveValidityChecker when the checker offers it.
    /// A* with inflation epsilon orders the search by g + epsilon h, h the LQMT cost-to-go
    /// (epsilon = 0: Dijkstra; epsilon = 1 with an admissible h: resolution-optimal). The LQMT
    /// bounds to goal regions are admissible but not always consistent, so at epsilon <= 1 (without
    /// a hierarchical prior) a cheaper path to an expanded state re-opens it; `expansions` counts
    /// such re-expansions too.
    ///
    /// State space: a FlatStateSpace of any order (the lattice has the space's order), or a 2-D/3-D
    /// RealVectorStateSpace (a velocity-control lattice, order 1). With a control::SpaceInformation
    /// the solution is a control::PathControl whose controls are the lattice inputs (a
    /// RealVectorControlSpace of the spatial dimension; where the yaw is planned, one more value,
    /// the yaw rate: controlsYawRate) and whose durations are tau, which must be a
    /// whole multiple of the propagation step; otherwise a geometric::PathGeometric (dense, or the
    /// lattice's states where its motions are the primitives: see path_resolution). The exact
    /// trajectory is getTrajectory(). With a control SpaceInformation, setup() propagates a few
    /// inputs with its StatePropagator and refuses one that does not end where the primitives end
    /// (the lattice is a chain of integrators); with a plain state checker (and collision_samples
    /// 0) each primitive is checked by that propagator's propagateWhileValid over tau, and the path
    /// holds the search's own states, so PathControl::check() tests exactly the states the search
    /// tested.
    ///
    /// Duplicate detection: states are keyed by exact integer lattice coordinates. The input grid has
    /// spacing du per axis, so after any sequence of primitives derivative m equals
    /// anchor_m(n) + du tau^{k-m}/(k-m)! I_m with integers I_m that follow
    /// I'_m = sum_{j=m}^{k-1} C(k-m, j-m) I_j + z (z the input's grid coordinate); see doc/design.md.
    /// When the start's derivatives are multiples of those spacings (e.g. a start at rest) the anchor
    /// is the start position and the key is I alone; otherwise the anchor drifts with the number of
    /// steps n and the key is (n, I). Two states share a key only when they are the same continuous
    /// state, so the trajectory is exactly C^{k-1} (it is rebuilt from the start by
    /// Trajectory::append, each primitive from the previous end).
    ///
    /// Goals: GoalState (position within the goal's threshold of the goal position, the closed ball,
    /// or per axis with `goal_position_norm` 0; with `goal_velocity_tolerance` and
    /// `goal_acceleration_tolerance`, velocity and acceleration within those distances of the goal's)
    /// with an admissible LQMT bound to the goal ball or box as heuristic (Lqmt::costToBall,
    /// Lqmt::costToBox; a subclass of GoalState, such as FlatGoalRegion, must
    /// also satisfy its own isSatisfied()); any other GoalRegion is tested with isSatisfied() and
    /// searched with h = 0. Other goal types: UNRECOGNIZED_GOAL_TYPE.
    ///
    /// Outcomes: EXACT_SOLUTION; INVALID_START (outside bounds, invalid, or beyond the limits, the
    /// thrust and tilt of its acceleration included);
    /// INVALID_GOAL; UNRECOGNIZED_GOAL_TYPE; APPROXIMATE_SOLUTION (path to the expanded state closest to
    /// the goal) when the termination condition, max_expansions or max_states ends the search after at least one
    /// expansion, TIMEOUT when it ends it before; INFEASIBLE (OMPL >= 1.6; ABORT on 1.5) when the graph is exhausted
    /// (no solution exists on this lattice; logged as such, and the progress property "search exhausted" is 1).
    ///
    /// The termination condition is polled before each expansion and before every 8th successor
    /// within one, so solve() returns promptly even in the middle of an expansion with a large
    /// control set.
    ///
    /// Calling solve() again for the same problem continues: after a success it returns the same
    /// solution; after a stop (termination condition, max_expansions or max_states) the search
    /// goes on where it stopped, its open list kept (a state interrupted in the middle of its
    /// expansion is expanded again; `expansions` counts across the calls). max_expansions,
    /// max_states, hierarchical_patience and path_resolution may be changed in between; every
    /// other setter starts afresh, as clear() does. A problem whose goal (object, state or
    /// threshold) or start state has changed, or that has start states added, is planned afresh:
    /// from the first valid start state added since the last search, else from the one that
    /// search planned from (with reuse_solution, a start on the last solution may be answered by
    /// its rest instead: setReuseSolution).
    ///
    /// @par External documentation
    /// S. Liu, N. Atanasov, K. Mohta, V. Kumar, Search-based motion planning for quadrotors using
    /// linear quadratic minimum time control, IROS 2017. S. Liu, K. Mohta, N. Atanasov, V. Kumar,
    /// Search-based motion planning for aggressive flight in SE(3), IEEE RA-L 3(3), 2018.
    class LatticePlanner : public ompl::base::Planner
    {
    public:
        explicit LatticePlanner(const ompl::base::SpaceInformationPtr &si);
        ~LatticePlanner() override;

        ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition &ptc) override;
        void clear() override;
        void setup() override;
        void getPlannerData(ompl::base::PlannerData &data) const override;

        /// The exact trajectory of the last solution (exact or approximate), if any. The problem
        /// definition holds its path, and no earlier solution of this planner: each solution added
        /// (an anytime improvement, a solve() after a timeout) replaces the one added before it,
        /// which OMPL would otherwise rank by length, ahead of a cheaper but longer path.
        const std::optional<Trajectory> &getTrajectory() const { return trajectory_; }

        /// @name Parameters (each also declared with declareParam under the name in brackets)
        /// @{
        /// [order] control order; must equal the FlatStateSpace's order (1 for a RealVectorStateSpace)
        void setOrder(unsigned int order) { setParameter("order", static_cast<double>(order)); }
        unsigned int getOrder() const { return settings_.order; }
        /// [tau] duration of every primitive, s (default 0.2, as in RA-L 2018)
        void setTau(double tau) { setParameter("tau", tau); }
        double getTau() const { return settings_.tau; }
        /// [u_max] bound of the input per axis (default: the limit of the input's derivative, at
        /// most the limit of the derivative below divided by tau, so that one step along an axis
        /// keeps it; j_max / tau for snap). At setup, an input bound beyond the limit of the
        /// derivative it sets is refused (ompl::Exception naming both): every such primitive would
        /// break it.
        void setUMax(double uMax) { setParameter("u_max", uMax); }
        double getUMax() const;
        /// [u_max_z] bound of the z input (default: u_max)
        void setUMaxZ(double uMaxZ) { setParameter("u_max_z", uMaxZ); }
        double getUMaxZ() const;
        /// [u_samples] n: 2n+1 input values per axis (default 1)
        void setUSamples(unsigned int n) { setParameter("u_samples", static_cast<double>(n)); }
        unsigned int getUSamples() const { return settings_.uSamples; }
        /// [rho] weight of time in the cost (|u|^2 + rho) tau; unset: u_max^2 (timeWeight())
        void setRho(double rho) { setParameter("rho", rho); }
        double getRho() const { return timeWeight(settings_); }
        /// [epsilon] heuristic inflation, >= 1, or 0 for Dijkstra (default 5; with `anytime`, the
        /// first round's inflation; set 1 and anytime off for the paper's A*)
        void setEpsilon(double epsilon) { setParameter("epsilon", epsilon); }
        double getEpsilon() const { return settings_.epsilon; }
        /// [v_max], [a_max], [j_max] dynamic limits (default: the FlatStateSpace's limits)
        void setVMax(double v) { setParameter("v_max", v); }
        double getVMax() const { return settings_.limits[1]; }
        void setAMax(double a) { setParameter("a_max", a); }
        double getAMax() const { return settings_.limits[2]; }
        void setJMax(double j) { setParameter("j_max", j); }
        double getJMax() const { return settings_.limits[3]; }
        /// [thrust_min], [thrust_max] bounds of the mass-normalised thrust |a + g e3| along every
        /// primitive and at the start, m/s^2 (exact, FlightLimits.h). thrust_min >= 0 (default 0:
        /// no lower bound); thrust_max > 0 or infinity (default infinity: unset, no upper bound).
        /// thrust_min > thrust_max is refused at setup.
        void setThrustMin(double f) { setParameter("thrust_min", f); }
        double getThrustMin() const { return settings_.thrustMin; }
        void setThrustMax(double f) { setParameter("thrust_max", f); }
        double getThrustMax() const { return settings_.thrustMax; }
        /// [tilt_max] the largest angle between the thrust and the vertical, degrees, in (0, 180],
        /// or infinity (default: unset, no bound); along every primitive and at the start (exact).
        void setTiltMax(double degrees) { setParameter("tilt_max", degrees); }
        double getTiltMax() const { return settings_.tiltMaxDeg; }
        /// [body_rate_max] the largest roll/pitch rate |omega_xy| = |j - (j . z_B) z_B| / |a + g e3|,
        /// rad/s, > 0, or infinity (default: unset, no bound); along every primitive (exact). Needs
        /// order >= 3 (below it the attitude jumps between primitives): refused at setup otherwise.
        /// The prior searches of hierarchical mode ignore these four limits (a heuristic only; the
        /// lower orders hold no body rate and a piecewise-constant attitude).
        void setBodyRateMax(double rate) { setParameter("body_rate_max", rate); }
        double getBodyRateMax() const { return settings_.bodyRateMax; }
        /// [yaw_rate_max] rad/s, > 0, or infinity (default). On a FlatStateSpace with yaw the yaw is
        /// planned: each input of position is paired with 2m+1 yaw rates in [-yaw_rate_max,
        /// yaw_rate_max] (m = yaw_samples), so the limit holds by construction, and it must be set
        /// (setup refuses infinity there). The yaw's effort w^2 tau adds to a primitive's cost
        /// (Primitive::cost), and the heuristic takes the larger of the LQMT bound (over durations
        /// the yaw's turn to the goal's tolerance needs at least) and the yaw's own bound
        /// d^2 / T + rho T. Without yaw in the space the yaw is held and meets any limit; so it is
        /// where the goal leaves the yaw free and the validity checker's verdicts do not depend on
        /// it (PrimitiveValidityChecker::dependsOnYaw() false, e.g. one ellipsoid): turning could
        /// only add cost, so the plan and the search are those without yaw.
        void setYawRateMax(double rate) { setParameter("yaw_rate_max", rate); }
        double getYawRateMax() const { return settings_.yawRateMax; }
        /// [yaw_samples] m >= 1 (default 1: the yaw rates -w, 0, w).
        void setYawSamples(unsigned int m) { setParameter("yaw_samples", static_cast<double>(m)); }
        unsigned int getYawSamples() const { return settings_.yawSamples; }
        /// [goal_yaw_tolerance] rad, >= 0, or infinity (default: the yaw is free at the goal): the
        /// goal then asks for the goal state's yaw within it, modulo 2 pi (so does a FlatGoalRegion's
        /// own yaw tolerance: the smaller one is the search's). Needs a FlatStateSpace with yaw.
        void setGoalYawTolerance(double tolerance) { setParameter("goal_yaw_tolerance", tolerance); }
        double getGoalYawTolerance() const { return settings_.goalYawTolerance; }
        /// [fov_half_angle] degrees, in (0, 180], or infinity (default: unset). The heading (cos yaw,
        /// sin yaw) within it of the horizontal velocity wherever the horizontal speed exceeds
        /// fov_min_speed (a camera along the direction of travel, the authors' field-of-view check),
        /// along every primitive by withinHeading() (FlightLimits.h: certified, refusing what its
        /// bound cannot settle). Needs a FlatStateSpace with yaw: refused at setup otherwise.
        void setFovHalfAngle(double degrees) { setParameter("fov_half_angle", degrees); }
        double getFovHalfAngle() const { return settings_.fovHalfAngleDeg; }
        /// [fov_min_speed] m/s, > 0 (default 0.5): the heading constraint holds above it (at a
        /// speed near 0 the heading of the velocity is undefined).
        void setFovMinSpeed(double speed) { setParameter("fov_min_speed", speed); }
        double getFovMinSpeed() const { return settings_.fovMinSpeed; }
        /// [limit_norm] 0: per axis (L-infinity, as the paper), 2: Euclidean norm (default: the
        /// FlatStateSpace's FlatLimits::norm, Euclidean unless set; Euclidean on a RealVectorStateSpace)
        void setLimitNorm(int norm) { setParameter("limit_norm", static_cast<double>(norm)); }
        int getLimitNorm() const { return settings_.limitNorm == LimitNorm::Infinity ? 0 : 2; }
        /// [goal_velocity_tolerance] |v - v_goal| allowed at the goal, m/s (default: infinite, free)
        void setGoalVelocityTolerance(double tolerance) { setParameter("goal_velocity_tolerance", tolerance); }
        double getGoalVelocityTolerance() const { return settings_.goalVelocityTolerance; }
        /// [goal_acceleration_tolerance] |a - a_goal| allowed at the goal, m/s^2, orders >= 3 (whose
        /// states hold acceleration; default: infinite, free)
        void setGoalAccelerationTolerance(double tolerance) { setParameter("goal_acceleration_tolerance", tolerance); }
        double getGoalAccelerationTolerance() const { return settings_.goalAccelerationTolerance; }
        /// [goal_position_norm] how the GoalState's threshold bounds the position: 2, within that
        /// Euclidean distance (default); 0, per axis (|p_i - g_i| <= threshold, as the authors'
        /// library tests its goal)
        void setGoalPositionNorm(int norm) { setParameter("goal_position_norm", static_cast<double>(norm)); }
        int getGoalPositionNorm() const { return settings_.goalPerAxis ? 0 : 2; }
        /// [anytime] anytime search (ARA*-style): the first solution at `epsilon`, then rounds of
        /// decreasing inflation (epsilon - 1 scaled by anytime_factor each round, 1 below 1.01)
        /// that reuse the search graph (ARA*: a round above epsilon 1 expands a state once, a state
        /// it reaches again more cheaply is expanded in the next round; the round at epsilon 1
        /// re-opens such states at once); a round ends
        /// when no open entry is below the best cost at its inflation, and entries whose g + h is no
        /// cheaper than the best cost are dropped. Each better solution is added to the problem
        /// definition, reported through its intermediate-solution callback and the "best cost"
        /// property. solve() returns at the termination condition (EXACT_SOLUTION with the best so
        /// far; a further solve() goes on improving it), when the round at epsilon 1 ends (the
        /// lattice optimum, the same cost as Dijkstra's with an admissible heuristic), or when the
        /// problem's optimization objective is satisfied by a geometric solution. Sets the planner's
        /// specs().optimizingPaths. Without a GoalState (no heuristic) the first solution is already
        /// optimal. (default true: a first solution soon at epsilon 5, then the optimum; false:
        /// one search at `epsilon`, as the paper)
        void setAnytime(bool on) { setParameter("anytime", on ? 1.0 : 0.0); }
        bool isAnytime() const { return settings_.anytime; }
        /// [anytime_factor] the factor of epsilon - 1 from one anytime round to the next, in (0, 1)
        /// (default 0.5: 10, 5.5, 3.25, 2.13, 1.56, ...)
        void setAnytimeFactor(double factor) { setParameter("anytime_factor", factor); }
        double getAnytimeFactor() const { return settings_.anytimeFactor; }
        /// [reuse_solution] replanning without a search: when solve() meets a new problem (a start
        /// state added or replaced) with the same goal object, and the new start equals a state of
        /// the last exact solution (Trajectory::sameJunction),
        /// the rest of that solution from there, recomputed from the new start, is the solution if
        /// each of its primitives passes the current checks (limits, bounds and the validity
        /// checker as it is now) and it still ends in the goal; lastSolutionReused() then says so,
        /// and no expansion is made. Otherwise the problem is searched as usual. Meant for a
        /// validity checker that only ever refuses more (a map that gains obstacles): at epsilon 1
        /// the rest then costs the lattice optimum from the new start, because the suffix of an
        /// optimal path is optimal and no cheaper path can have appeared. A checker that frees
        /// space may admit a cheaper plan, which the rest misses. (default false)
        void setReuseSolution(bool on) { setParameter("reuse_solution", on ? 1.0 : 0.0); }
        bool isReuseSolution() const { return settings_.reuseSolution; }
        /// Whether the last solve() answered with the rest of the previous solution (see
        /// setReuseSolution).
        bool lastSolutionReused() const { return reused_; }
        /// [hierarchical] plan the same problem one order lower first (a chain down to order 1) and
        /// use that trajectory as the heuristic (RA-L 2018, section V): for a state at time t, the
        /// LQMT cost to the prior's state at t (position and the derivatives the prior holds
        /// continuously fixed) plus rho times the prior's remaining duration; past the prior's end,
        /// the plain heuristic. Not admissible: epsilon's bound and resolution optimality no longer
        /// hold. The prior shares the termination condition; if it fails, the plain heuristic is
        /// used (logged). The goal stays the real goal region. (default false)
        void setHierarchical(bool on) { setParameter("hierarchical", on ? 1.0 : 0.0); }
        bool isHierarchical() const { return settings_.hierarchical; }
        /// [hierarchical_patience] hierarchical mode: when the guided search has come no closer to
        /// the goal for max(1,000, patience x the priors' expansions) expansions, it drops the prior
        /// and goes on with the plain heuristic, keeping its graph (every open state re-queued;
        /// logged). A prior that leads into a dead end (e.g. a bang-bang manoeuvre the higher order
        /// cannot follow in time) then costs a bounded detour; but a search that must move away from
        /// the goal for long (around obstacles) may drop a prior it needed (measured in
        /// doc/design.md). Applies at every level of the chain. (default 0: keep the prior to the end)
        void setHierarchicalPatience(double patience) { setParameter("hierarchical_patience", patience); }
        double getHierarchicalPatience() const { return settings_.hierarchicalPatience; }
        /// [hierarchical_share] the share of max_expansions the prior searches may use together, in
        /// (0, 1]: the order k-1 prior gets this share of max_expansions, its own prior this share
        /// of that, and so on. A prior that is not found within it is abandoned (logged) and the
        /// search uses the plain heuristic with the whole budget, so a chain of priors never starves
        /// the search of its expansions. Time is shared through the termination condition.
        /// (default 0.1)
        void setHierarchicalShare(double share) { setParameter("hierarchical_share", share); }
        double getHierarchicalShare() const { return settings_.hierarchicalShare; }
        /// Use this trajectory as the prior of hierarchical mode instead of planning one (std::nullopt
        /// to plan it again). Any order of the space's dimension; used when `hierarchical` is on and the
        /// order is >= 2 (velocity control has nothing to fix at the prior's states).
        void setPriorTrajectory(std::optional<Trajectory> prior);
        /// Expansions of the prior searches of the last solve(): the lower-order ones of hierarchical
        /// mode, or the held-yaw search of held_yaw (0 without either).
        unsigned long long priorExpansions() const { return priorExpansions_; }
        /// [geodesic_bound] an obstacle-aware lower bound on the time to the goal: when the
        /// validity checker certifies free space (PrimitiveValidityChecker::freeSpaceScale(), e.g.
        /// EllipsoidValidityChecker in Certified mode), breadth-first hop counts to the goal over a
        /// voxel grid of the bounds (voxels that cannot hold the body's centre closed) bound the
        /// L-infinity length of any valid path, so its duration at the speed limit; the LQMT bound
        /// is then minimised over durations at least that long, which keeps it admissible. A state
        /// from which no open voxels lead to the goal gets an infinite bound, and a search whose
        /// open states all have one ends as exhausted. The grid is built once per goal and bounds,
        /// at most 2^20 voxels of the checker's scale / sqrt(dim), one free-space query each
        /// (fast against clouds and shapes, seconds against large meshes). On the bundled scenes
        /// it saves at most 15 % of the expansions (the cost there is mostly effort, which the
        /// bound does not see; doc/design.md). (default false)
        void setGeodesicBound(bool on) { setParameter("geodesic_bound", on ? 1.0 : 0.0); }
        bool isGeodesicBound() const { return settings_.geodesicBound; }
        /// [held_yaw] where the yaw is planned (a FlatStateSpace with yaw, a body or goal that
        /// depends on it) and the start's yaw lies within the goal's yaw tolerance, a search of the
        /// same problem with the yaw held (no yaw-rate inputs) takes turns with the yaw search for
        /// a GoalState, while epsilon > 1 and no prior guides the search: 64 expansions of the yaw
        /// search, then 64 x (2 yaw_samples + 1) of the held one (as many successors). A plan of
        /// the held search is a plan of the yaw lattice too; when its cost is at most epsilon times
        /// the start's lower bound (the heuristic there, at most the yaw lattice's optimum) it
        /// carries the yaw search's guarantee and answers: without `anytime` it is the solution,
        /// with `anytime` the first one, and the yaw search goes on for cheaper ones only. A held
        /// plan above that bound leaves the yaw search alone (it is the solution only if the yaw
        /// search stops, by the termination condition, max_expansions or max_states, without a
        /// plan: exact, without the epsilon bound, as a stopped search's shot); a held search that
        /// ends without a plan leaves the yaw search alone too. So a query the held yaw can fly
        /// costs the held search's expansions and a third as many of the yaw search's (with
        /// yaw_samples 1), and one that needs the yaw the yaw search's and three times as many of
        /// the held search's (1.75 to 3.1 times the time measured: doc/design.md). The held search's
        /// expansions count as prior expansions (the "prior expansions" property); it has its own
        /// max_expansions and max_states. (default true)
        void setHeldYaw(bool on) { setParameter("held_yaw", on ? 1.0 : 0.0); }
        bool isHeldYaw() const { return settings_.heldYaw; }
        /// [analytic_expansion] while the search is inflated (epsilon > 1), each expanded state
        /// tries a shot into a GoalState's (or FlatGoalRegion's) ball or box (Fast-Planner's shot
        /// trajectory), meeting the velocity and acceleration tolerances it sets: for every
        /// length of up to 16 primitives of tau, the piecewise-constant input of least effort that
        /// takes the state to the goal's point nearest its free drift (and to the goal's velocity
        /// and acceleration where it sets a tolerance for them; the yaw turned evenly to a goal's
        /// yaw within yaw_rate_max), the discrete-time counterpart of the LQMT polynomial; the two
        /// cheapest within u_max on every axis are checked like any primitive (limits exactly,
        /// bounds, heading, the validity checker), and the first that passes is queued as a goal
        /// state at its cost, taken only when no open entry is cheaper, as the lattice's own goal
        /// states are. A search stopped (termination condition, max_expansions, max_states) before
        /// any solution returns the cheapest shot it holds as its exact solution. Its inputs lie off the lattice's grid
        /// (analyticPieces() counts them), the trajectory stays exact and continuous up to the derivative below the
        /// input. At epsilon 1 the search is the lattice's alone (the paper's A*, Dijkstra's cost), so the anytime
        /// search ends at the lattice optimum or at a cheaper solution that ends with a shot. Other goals (no
        /// GoalState, or a subclass whose own test is unknown) get no shots. (default true)
        void setAnalyticExpansion(bool on) { setParameter("analytic_expansion", on ? 1.0 : 0.0); }
        bool isAnalyticExpansion() const { return settings_.analyticExpansion; }
        /// [max_expansions] expansions before the search stops with an approximate solution
        /// (default 1,000,000). The held-yaw search of held_yaw has the same bound (the prior
        /// searches of hierarchical mode hierarchical_share of it).
        void setMaxExpansions(unsigned int n) { setParameter("max_expansions", static_cast<double>(n)); }
        unsigned int getMaxExpansions() const { return settings_.maxExpansions; }
        /// [max_states] states the search may hold (reached through a checked primitive, open or
        /// closed) before it stops with an approximate solution: the bound on its memory with the
        /// queue's unchecked candidates (up to one per input of each expanded state, 48 bytes each),
        /// about 0.6 kB per state on a jerk search of 125 inputs (default 10,000,000, about 6 GB).
        /// The prior searches of hierarchical mode and the held-yaw search of held_yaw have the
        /// same bound, each (with held_yaw, up to twice the memory).
        void setMaxStates(unsigned int n) { setParameter("max_states", static_cast<double>(n)); }
        unsigned int getMaxStates() const { return settings_.maxStates; }
        /// Most collision_samples per primitive (a larger value is refused).
        static constexpr unsigned int kMaxCollisionSamples = 10000;
        /// Least non-zero path_resolution, seconds (a finer one is refused: the path's size).
        static constexpr double kMinPathResolution = 1e-4;
        /// [collision_samples] states checked per primitive, end included; 0 derives the number from
        /// the primitive's maximum speed and the validity-checking resolution (default 0; at most
        /// kMaxCollisionSamples)
        void setCollisionSamples(unsigned int n) { setParameter("collision_samples", static_cast<double>(n)); }
        unsigned int getCollisionSamples() const { return settings_.collisionSamples; }
        /// [path_resolution] seconds between the states of the returned geometric path; 0 uses the
        /// collision samples of each primitive, so PathGeometric::check() sees the checked states,
        /// or at order 1 with a PrimitiveValidityChecker the primitives' ends alone (a primitive is
        /// then a straight segment the space interpolates exactly, certified at every instant)
        /// (default 0; otherwise at least kMinPathResolution)
        void setPathResolution(double dt) { setParameter("path_resolution", dt); }
        double getPathResolution() const { return settings_.pathResolution; }
        /// [threads] threads a search uses, 1..LatticePlannerSettings::kMaxThreads. With more than
        /// one, and a checker that validates whole primitives without shape tokens (the
        /// EllipsoidValidityChecker), the other threads check the candidates of each expansion
        /// ahead of the search from its 2,000th expansion on, or from the expansion after its
        /// 1,000th candidate in collision if that comes first, newest expansion first; the search
        /// takes a verdict computed ahead or computes it itself, so plans, costs, expansions and
        /// pruned counts are those of one thread, bit for bit, and only the time differs. The
        /// checker must be thread-safe for const calls (PrimitiveValidityChecker's contract).
        /// (default: the hardware's threads)
        void setThreads(unsigned int n) { setParameter("threads", static_cast<double>(n)); }
        unsigned int getThreads() const { return settings_.threads; }
        /// @}

        /// Expansions of the last solve().
        unsigned long long expansions() const;
        /// How many primitives at the end of the current solution an analytic expansion made (see
        /// setAnalyticExpansion; 0: every primitive is one of the lattice's).
        unsigned int analyticPieces() const { return analyticPieces_; }
        /// Successors the last solve() pruned (also the progress properties "pruned beyond limits",
        /// "pruned out of bounds", "pruned in collision"): what an exhausted search ran into. A
        /// successor is counted each time it is pruned, from every parent.
        unsigned long long prunedBeyondLimits() const;
        unsigned long long prunedOutOfBounds() const;
        unsigned long long prunedInCollision() const;

        /// Every setting at once: each field checked as its setter checks it (ompl::Exception naming
        /// the first one out of range, in the order of the struct's fields; nothing is set then).
        /// Unset input bounds and rho stay unset. Starts afresh, as clear() does.
        void setSettings(const LatticePlannerSettings &settings);
        const LatticePlannerSettings &settings() const { return settings_; }

    private:
        /// Checks `value` by the parameter's row and sets it (ompl::Exception naming it when out of
        /// range); a row that restarts the search clears the planner.
        void setParameter(const detail::PlannerParameter &parameter, double value);
        void setParameter(const char *name, double value);
        detail::ParameterContext parameterContext() const;
        /// Throws unless the control SpaceInformation's propagator ends where the primitives end.
        void requireLatticePropagator(const ompl::control::SpaceInformation &csi, unsigned int steps) const;
        /// The goal of pdef_ (none: an unrecognized type); `valid` is false when its state is out of
        /// bounds, invalid or not finite.
        std::optional<detail::SearchGoal> readGoal(bool &valid) const;
        /// The first of pdef_'s start states from index `from` that is valid and within the limits,
        /// and its index.
        std::optional<FlatState> firstValidStart(const detail::PrimitiveChecks &checks, unsigned int from,
                                                 unsigned int &index) const;
        /// True when pdef_ still poses the problem of the last search.
        bool sameProblem() const;
        /// The state space is a FlatStateSpace with yaw: the yaw is planned.
        bool plansYaw() const;
        /// The rest of `previous` (an exact solution) from its first state equal to `start`,
        /// recomputed from `start`, if every primitive passes `search`'s checks and its end the goal.
        std::optional<Trajectory> reusableRest(const Trajectory &previous, const detail::LatticeSearch &search,
                                               const FlatState &start) const;
        /// The search of `goal` (with `holdYaw`, without yaw-rate inputs), its counters into `progress`.
        std::unique_ptr<detail::LatticeSearch> makeSearch(const detail::SearchGoal &goal, bool holdYaw,
                                                          detail::SearchProgress &progress) const;
        /// With held_yaw: the held search's turns beside the yaw search last_ (both started); returns
        /// the status when the held plan answers without anytime (the held search becomes last_),
        /// satisfies the objective or the termination condition came, or when the yaw search ended
        /// the solve; else nullopt (last_ runs on alone, bounded by a held plan that answered with
        /// anytime, then kept in heldPlan_)
        std::optional<ompl::base::PlannerStatus> takeTurns(std::unique_ptr<detail::LatticeSearch> &held,
                                                           const ompl::base::PlannerTerminationCondition &ptc);
        /// Runs last_ on and reports it (the held-yaw plan standing where last_ found none cheaper).
        ompl::base::PlannerStatus runLast(const ompl::base::PlannerTerminationCondition &ptc);
        /// The geodesic bound's grid for this goal (built, or the cached one), or null without one.
        const detail::HopField *hopFieldFor(const detail::PrimitiveChecks &checks, const FlatState &goal,
                                            double radius);
        std::optional<Trajectory> priorFor(const detail::PrimitiveChecks &checks, const FlatState &start,
                                           const FlatState &goal, double radius,
                                           const ompl::base::PlannerTerminationCondition &ptc);
        /// The planner status of a search's outcome, the solution added to pdef_.
        ompl::base::PlannerStatus report(detail::SearchOutcome outcome);
        ompl::base::PlannerStatus finish(const detail::LatticeSearch &search, int node, bool exact);
        /// Adds `path` to pdef_ in place of the last path this planner added, if pdef_ still holds it.
        void replaceSolution(const ompl::base::PathPtr &path, bool exact, double difference);
        /// The control path of the search's states and inputs up to `node`.
        std::shared_ptr<ompl::control::PathControl> controlPath(const detail::LatticeSearch &search, int node,
                                                                const ompl::control::SpaceInformationPtr &csi) const;
        /// A control path of a trajectory: its states at the primitives' ends, their inputs and durations.
        std::shared_ptr<ompl::control::PathControl> controlPath(const Trajectory &trajectory,
                                                                const ompl::control::SpaceInformationPtr &csi) const;
        /// An anytime solution published (see setAnytime); true when the objective is satisfied.
        bool publish(int node, double epsilon);
        /// The solution path in pdef_, of `cost`, to the intermediate-solution callback; true when
        /// it satisfies the optimization objective.
        bool announce(double cost);
        /// trajectory_ as a geometric path whose motions PathGeometric::check() tests are the checked
        /// ones (see path_resolution).
        std::shared_ptr<ompl::geometric::PathGeometric> geometricPath(const detail::PrimitiveChecks &checks) const;

        LatticePlannerSettings settings_;
        unsigned int dim_{0};
        std::optional<Trajectory> givenPrior_;
        struct HopCache;
        std::shared_ptr<HopCache> hopCache_;  // the geodesic bound's grid, for one goal and bounds

        std::optional<Trajectory> trajectory_;
        std::unique_ptr<detail::LatticeSearch> last_;
        /// (held_yaw with anytime) the held-yaw plan, the solution until last_ finds a cheaper one
        struct HeldPlan
        {
            Trajectory trajectory;
            unsigned int pieces;  ///< analyticPieces()
            double cost;
            ompl::base::PathPtr path;
        };
        std::optional<HeldPlan> heldPlan_;
        /// (held_yaw) the held search whose plan lies above the bound: the solution of a yaw search
        /// that the termination condition, max_expansions or max_states stops without one
        std::unique_ptr<detail::LatticeSearch> heldFallback_;
        /// what the last search was for (see sameProblem())
        struct Problem
        {
            const ompl::base::ProblemDefinition *pdef = nullptr;
            const ompl::base::Goal *goal = nullptr;
            unsigned int starts = 0;      ///< start states it had
            unsigned int startIndex = 0;  ///< the one it planned from
        } lastProblem_;
        bool solved_{false};
        bool reused_{false};              ///< the last solve() reused the previous solution
        unsigned int analyticPieces_{0};  ///< see analyticPieces()
        int published_{-1};               ///< the node of the last anytime solution added to pdef_
        ompl::base::PathPtr added_;       ///< the last path added to a problem definition
        std::unique_ptr<detail::SearchProgress> progress_;
        std::unique_ptr<detail::SearchProgress> heldProgress_;  ///< the held-yaw search's counters
        std::atomic<unsigned long long> priorExpansions_{0};
        std::atomic<bool> exhausted_{false};
        std::atomic<double> bestCost_;
    };

    /// Fits ompl::base::PlannerAllocator.
    ompl::base::PlannerPtr allocLatticePlanner(const ompl::base::SpaceInformationPtr &si);
}  // namespace flatlattice
