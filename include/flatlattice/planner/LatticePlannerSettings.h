/// @file LatticePlannerSettings.h
/// @brief Every setting of LatticePlanner in one struct (each also a declared OMPL parameter).
#pragma once

#include "flatlattice/core/Types.h"

#include <array>
#include <limits>
#include <optional>
#include <thread>

namespace flatlattice
{
    /// @brief The settings of a LatticePlanner; the declared parameter of each field is in brackets.
    ///
    /// LatticePlanner::setSettings() checks every field (ompl::Exception naming the first one out of
    /// range, nothing set then); each setter of LatticePlanner, and each declared parameter set by
    /// name, checks and sets one, with the same check. The prior searches of hierarchical
    /// mode run with a copy of these (lowerOrderSettings()), so a field reaches every level of the
    /// chain unless that function says otherwise.
    struct LatticePlannerSettings
    {
        static constexpr double kInf = std::numeric_limits<double>::infinity();

        /// [order] control order: the FlatStateSpace's order (1 for a RealVectorStateSpace)
        unsigned int order{1};
        /// [tau] duration of every primitive, s (RA-L 2018's primitives last 0.2 s)
        double tau{0.2};
        /// [u_max] bound of the input per axis; unset: the limit of the input's derivative, at most
        /// the limit of the derivative below divided by tau (LatticePlanner::setUMax)
        std::optional<double> uMax;
        /// [u_max_z] bound of the z input; unset: u_max
        std::optional<double> uMaxZ;
        /// [u_samples] n: 2n+1 input values per axis, 1..50
        unsigned int uSamples{1};
        /// [rho] weight of time in the cost (|u|^2 + rho) tau, >= 0; unset: u_max^2 (inputBound()),
        /// so that effort and time weigh alike in a primitive at the input's bound whatever the
        /// order and units (the authors' demos weigh time by 10)
        std::optional<double> rho;
        /// [epsilon] heuristic inflation, >= 1, or 0 for Dijkstra: larger finds a plan sooner. At 1
        /// (and 0) the plan is the lattice optimum; above 1 it is weighted A*, which does not re-open
        /// states, so the bound of epsilon times the optimum holds where the heuristic is
        /// consistent (the LQMT bounds are admissible, not always consistent: doc/design.md); with
        /// `anytime`, the inflation of the first round (default 5: a first solution fast, improved
        /// to the proven optimum with the time that remains)
        double epsilon{5.0};
        /// [v_max], [a_max], [j_max] dynamic limits, index m for derivative m (index 0 unused); the
        /// planner's constructor takes them from the FlatStateSpace's FlatLimits
        std::array<double, kMaxOrder> limits{0.0, FlatLimits{}.velocity, FlatLimits{}.acceleration, FlatLimits{}.jerk};
        /// [limit_norm] how `limits` bound a derivative (the FlatStateSpace's norm by default)
        LimitNorm limitNorm{LimitNorm::Euclidean};
        /// [thrust_min], [thrust_max] bounds of the mass-normalised thrust |a + g e3|, m/s^2
        /// (0 and infinity: unset)
        double thrustMin{0.0};
        double thrustMax{kInf};
        /// [tilt_max] the largest angle between the thrust and the vertical, degrees (infinity: unset)
        double tiltMaxDeg{kInf};
        /// [body_rate_max] the largest roll/pitch rate, rad/s, orders >= 3 (infinity: unset)
        double bodyRateMax{kInf};
        /// [yaw_rate_max] the largest yaw rate, rad/s: the bound of the yaw-rate inputs where the
        /// FlatStateSpace holds a yaw (needed there), else met by the held yaw (infinity: unset)
        double yawRateMax{kInf};
        /// [yaw_samples] m: the yaw-rate inputs are 2m+1 values in [-yaw_rate_max, yaw_rate_max]
        /// beside each input of position (a FlatStateSpace with yaw)
        unsigned int yawSamples{1};
        /// [fov_half_angle] the heading within this angle of the horizontal velocity, degrees, in
        /// (0, 180], wherever the horizontal speed exceeds fov_min_speed (infinity: unset); the
        /// yaw planned
        double fovHalfAngleDeg{kInf};
        /// [fov_min_speed] m/s, > 0: the horizontal speed above which fov_half_angle holds
        double fovMinSpeed{0.5};
        /// [goal_velocity_tolerance] |v - v_goal| allowed at the goal, m/s (infinity: free)
        double goalVelocityTolerance{kInf};
        /// [goal_acceleration_tolerance] |a - a_goal| allowed at the goal, m/s^2 (infinity: free)
        double goalAccelerationTolerance{kInf};
        /// [goal_yaw_tolerance] |yaw - yaw_goal| modulo 2 pi allowed at the goal, rad (infinity:
        /// free); a FlatStateSpace with yaw
        double goalYawTolerance{kInf};
        /// [goal_position_norm] false: within the GoalState's threshold in the Euclidean norm (2);
        /// true: per axis (0)
        bool goalPerAxis{false};
        /// [anytime] after a first solution at `epsilon`, go on with decreasing inflation until
        /// epsilon 1 proves the lattice optimum (or the termination condition; the best solution so
        /// far is returned). Off: solve() returns the first solution found at `epsilon`. The prior
        /// searches of hierarchical mode return their first solution either way.
        bool anytime{true};
        /// [anytime_factor] each round of the anytime search scales epsilon - 1 by this, in (0, 1)
        double anytimeFactor{0.5};
        /// [reuse_solution] a new problem with the same goal object and a new start state equal to a
        /// state of the last exact solution is answered by the rest of that solution, when it still
        /// passes every check and ends in the goal: no search (for replanning; default false)
        bool reuseSolution{false};
        /// [hierarchical] plan one order lower first and use that plan as the heuristic
        bool hierarchical{false};
        /// [hierarchical_patience] expansions without progress (x the priors' expansions) before the
        /// guided search drops its prior; 0 keeps it to the end (the order-2 level of the skir query
        /// with 125 inputs stalls for long, then solves guided; it fails within the budget without
        /// its prior)
        double hierarchicalPatience{0.0};
        /// [hierarchical_share] the share of max_expansions the prior searches may use together, in
        /// (0, 1]; a prior that needs more is abandoned and the plain heuristic used
        double hierarchicalShare{0.1};
        /// [geodesic_bound] the obstacle-aware lower bound on the time to the goal
        bool geodesicBound{false};
        /// [held_yaw] where the yaw is planned and the goal takes the start's, a search with the
        /// yaw held takes turns with the yaw search; its plan answers when it is within epsilon
        /// of the start's lower bound
        bool heldYaw{true};
        /// [analytic_expansion] while epsilon > 1, each expanded state tries a least-effort shot
        /// of up to 16 primitives into the goal, queued as a goal state at its cost
        /// (LatticePlanner::setAnalyticExpansion)
        bool analyticExpansion{true};
        /// [max_expansions] expansions before the search stops with an approximate solution, >= 1
        unsigned int maxExpansions{1000000};
        /// [max_states] states the search may hold, >= 1 (about 0.5 kB each)
        unsigned int maxStates{10000000};
        /// [collision_samples] states checked per primitive; 0 derives them from the speed
        unsigned int collisionSamples{0};
        /// [path_resolution] seconds between the returned geometric path's states; 0: the
        /// collision samples (at order 1 with a whole-primitive checker: the primitives' ends)
        double pathResolution{0.0};
        /// [threads] threads a search uses, 1..kMaxThreads: with more than one, the candidates'
        /// collision checks also run ahead on the others (results identical to one thread's);
        /// default: the hardware's threads (std::thread::hardware_concurrency), at most kMaxThreads
        unsigned int threads{defaultThreads()};

        /// Most `threads`.
        static constexpr unsigned int kMaxThreads = 64;
        /// The hardware's threads, within 1..kMaxThreads (1 when the hardware does not say).
        static unsigned int defaultThreads()
        {
            const unsigned int n = std::thread::hardware_concurrency();
            return n == 0 ? 1 : (n > kMaxThreads ? kMaxThreads : n);
        }

        /// True when a thrust, tilt or body-rate limit is set.
        bool flightLimited() const
        {
            return thrustMin > 0.0 || thrustMax < kInf || tiltMaxDeg < kInf || bodyRateMax < kInf;
        }
        /// True when the heading constraint is set.
        bool headingLimited() const { return fovHalfAngleDeg < kInf; }
    };

    /// u_max, or its default when unset: the limit of the input's derivative (orders 1-3), at most
    /// the limit of the derivative below divided by tau (orders >= 2), so that one step of tau
    /// along an axis moves the derivative below by at most its limit.
    double inputBound(const LatticePlannerSettings &s);
    /// rho, or its default when unset: inputBound(s)^2.
    double timeWeight(const LatticePlannerSettings &s);

    /// The settings of the prior search of hierarchical mode (one order lower): a copy of `s` with
    /// the order lowered by one, `hierarchical` on down to order 2 (a chain to velocity control),
    /// max_expansions the hierarchical_share of s's (at least 1; a level's own prior takes its
    /// share of that), rho set to timeWeight(s) (every level weighs time alike), `anytime` and
    /// `reuse_solution` off (a prior's first plan is its guide, planned once), the input bounds left to the lower
    /// order's default, and the thrust, tilt and body-rate limits unset (a lower order holds no body rate and a
    /// piecewise-constant attitude; the prior is a heuristic only), and the goal's yaw tolerance and
    /// the heading constraint unset (the prior's yaw, where its space holds one, is free at the goal).
    /// Needs s.order >= 2.
    LatticePlannerSettings lowerOrderSettings(const LatticePlannerSettings &s);
}  // namespace flatlattice
