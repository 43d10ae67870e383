/// @file Lqmt.h
/// @brief The Linear Quadratic Minimum Time cost-to-go (Liu et al., IROS 2017), the search heuristic.
#pragma once

#include "flatlattice/core/Types.h"

#include <array>
#include <vector>

namespace flatlattice
{
    /// The minimiser of the LQMT problem.
    struct LqmtSolution
    {
        double cost;      ///< min over T >= T_min of J_u(T) + rho T
        double duration;  ///< the T that attains it (infinite when rho = 0)
    };

    /// @brief Closed-form H = min over T >= T_min of J_u(T) + rho T between two flat states.
    ///
    /// J_u(T) is the least integral of |u|^2 (u the order-th derivative) over trajectories of
    /// duration exactly T from `from` to a target whose position and first `fixed` derivatives are
    /// prescribed, the others free. It is a sum of c_n / T^n, n = 1..2k-1, with c_n quadratic forms
    /// in dp and the boundary derivatives, derived by doc/derivations/lqmt.py (table in
    /// src/core/LqmtTable.inc; the script checks the table and the reference forms). The minimum over T is
    /// taken over T_min and every real root >= T_min of T^{2k} dC/dT, a polynomial of degree 2k
    /// (6 for jerk, 8 for snap; Polynomial::realRoots finds all of them).
    ///
    /// T_min bounds the duration of any trajectory within per-axis speed and acceleration limits
    /// (a Euclidean limit implies the same per-axis one): per axis a, the least time to move
    /// |dp_a| towards the target from the start's velocity, accelerating at a_max,a until v_max,a
    /// and cruising (minimumDuration()). Since any lattice path of duration T costs at least
    /// J_u(T) + rho T, H never exceeds the lattice cost-to-go: it is admissible for every order,
    /// snap included (no fallback is needed).
    ///
    /// Thread-safe: all queries are const.
    class Lqmt
    {
    public:
        /// @param order control order k in 1..4
        /// @param rho   weight of time, finite and >= 0 (rho = 0: the infimum is 0, reached as T -> inf)
        /// @param vMax  speed limit for T_min on every axis, > 0; +infinity means no limit; no
        ///              acceleration limit
        /// @throws std::invalid_argument naming the offending argument
        Lqmt(unsigned int order, double rho, double vMax);
        /// @param vMax  per-axis speed limits for T_min, each > 0 (+infinity: none on that axis)
        /// @param aMax  per-axis acceleration limits for T_min, each > 0 (+infinity: none); they
        ///              must hold along every trajectory the bound is used for (e.g. |u_a| for
        ///              acceleration control), or the bound is not admissible
        Lqmt(unsigned int order, double rho, const Vec3 &vMax, const Vec3 &aMax);

        unsigned int order() const { return order_; }
        double rho() const { return rho_; }
        const Vec3 &vMax() const { return vMax_; }
        const Vec3 &aMax() const { return aMax_; }

        /// @param fixed number of target derivatives prescribed besides position, 0..order-1
        ///        (0: only position, e.g. a goal with free velocity; order-1: the whole state)
        LqmtSolution solve(const FlatState &from, const FlatState &to, unsigned int fixed) const;
        double cost(const FlatState &from, const FlatState &to, unsigned int fixed) const
        {
            return solve(from, to, fixed).cost;
        }
        /// J_u(T): the minimum effort in exactly T > 0 seconds.
        double effort(const FlatState &from, const FlatState &to, unsigned int fixed, double T) const;
        /// A lower bound on the duration of any trajectory within the limits from `from` to `to`'s
        /// position: timeToBox() with half-width 0 over all three axes.
        double minimumDuration(const FlatState &from, const FlatState &to) const;
        /// @brief A lower bound on the duration of any trajectory within the limits from `from` to
        /// a position whose first `dim` coordinates lie within `halfWidth` of `centre`'s.
        ///
        /// Per axis, with d = |c_a - p_a| - halfWidth > 0 to cover and v0 the start's velocity
        /// towards c_a: no trajectory moves further by time t than the one accelerating at a_max
        /// from v0 until v_max and cruising, so T >= 2 d / (v0 + sqrt(v0^2 + 2 a_max d)) when
        /// d <= (v_max^2 - v0^2) / (2 a_max), else (v_max - v0) / a_max + (d - that distance) /
        /// v_max. The maximum over the axes, lowered by a relative 1e-12 for rounding.
        double timeToBox(const FlatState &from, const Vec3 &centre, double halfWidth, unsigned int dim) const;

        /// @brief A lower bound on the LQMT cost from `from` to any position within `radius` of
        /// `centre` (Euclidean), target derivatives free: admissible for a goal ball.
        ///
        /// With free target derivatives the least effort to reach position q in time T is
        /// w_k |q - d(T)|^2 / T^{2k-1}, where d(T) is where `from` drifts with zero input and
        /// w_k = (2k-1) ((k-1)!)^2; over the ball it is w_k (|c - d(T)| - r)_+^2 / T^{2k-1}.
        /// Young's inequality gives (x - r)_+^2 >= (x^2 - (1 + 1/e) r^2) / (1 + e) for every e > 0,
        /// so the cost to the centre with c_{2k-1} lowered by (1 + 1/e) w_k r^2 and the effort
        /// scaled by 1 / (1 + e) is below the ball's cost for every T; its minimum over
        /// T >= timeToBox(from, c, r, 3) (the ball lies in that box), clamped at 0, is a valid bound. Two values of e
        /// are tried and the larger bound returned: e = r / (x - r) is tight where |c - d(T)| = x, with x the start's
        /// distance |c - p|, then the drift's distance |c - d(T1)| at the duration T1 that minimised the first bound.
        /// Returns 0 inside the ball.
        double costToBall(const FlatState &from, const Vec3 &centre, double radius) const;
        /// costToBall() given `tMin` = timeToBox(from, centre, radius, 3), for a caller that has it
        /// already (the same value, bit for bit, when it is that).
        double costToBall(const FlatState &from, const Vec3 &centre, double radius, double tMin) const;

        /// @brief A lower bound on the LQMT cost from `from` to any position whose first `dim`
        /// coordinates lie within `halfWidth` of `centre`'s (per axis: the box of a per-axis goal
        /// test), target derivatives free: admissible for that box.
        ///
        /// The least effort splits over the axes: w_k sum_a (|c_a - d_a(T)| - h)_+^2 / T^{2k-1}.
        /// costToBall's inequality is applied per axis with its own e_a (an axis already within its
        /// slab is dropped: 0 bounds its term), so the bound is as tight per axis as the ball's is
        /// along its one direction; the ball circumscribing the box (radius h sqrt(dim)) is far
        /// looser where one axis dominates. T >= timeToBox(from, c, h, dim). Returns 0 inside.
        double costToBox(const FlatState &from, const Vec3 &centre, double halfWidth, unsigned int dim) const;
        /// costToBox() given `tMin` = timeToBox(from, centre, halfWidth, dim), for a caller that has
        /// it already (the same value, bit for bit, when it is that).
        double costToBox(const FlatState &from, const Vec3 &centre, double halfWidth, unsigned int dim,
                         double tMin) const;

    private:
        struct Term
        {
            unsigned int n;  // power of 1/T
            unsigned int i, j;
            double w;
        };
        /// w_k = (2k-1) ((k-1)!)^2, the free-end effort weight.
        double freeEndWeight() const;
        /// Where `from` is after T seconds with zero input.
        Vec3 driftAt(const FlatState &from, double T) const;
        /// min over T >= tMin of sum_n c_n / T^n + rho T.
        LqmtSolution minimize(const std::array<double, 2 * kMaxOrder> &c, double tMin) const;
        /// c_n for n = 1..2k-1 (index n).
        std::array<double, 2 * kMaxOrder> coefficients(const FlatState &from, const FlatState &to,
                                                       unsigned int fixed) const;

        unsigned int order_;
        double rho_;
        Vec3 vMax_;
        Vec3 aMax_;
        bool finiteLimits_ = false;                       ///< both limits finite on every axis
        Vec3 inverseV_, halfInverseA_;                    ///< 1 / vMax_ and 1 / (2 aMax_), per axis
        std::array<std::vector<Term>, kMaxOrder> terms_;  // per number of fixed derivatives
    };
}  // namespace flatlattice
