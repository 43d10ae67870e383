/// @file Lqmt.h
/// @brief The Linear Quadratic Minimum Time cost-to-go (Liu et al., IROS 2017), the search heuristic.
#pragma once

#include "flatlattice/Types.h"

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
    /// src/LqmtTable.inc; the script checks the table and the reference forms). The minimum over T is
    /// taken over T_min and every real root >= T_min of T^{2k} dC/dT, a polynomial of degree 2k
    /// (6 for jerk, 8 for snap; Polynomial::realRoots finds all of them).
    ///
    /// T_min = |dp|_inf / v_max bounds the duration of any trajectory within a per-axis (and so
    /// also a Euclidean) speed limit. Since any lattice path of duration T costs at least
    /// J_u(T) + rho T, H never exceeds the lattice cost-to-go: it is admissible for every order,
    /// snap included (no fallback is needed).
    ///
    /// Thread-safe: all queries are const.
    class Lqmt
    {
    public:
        /// @param order control order k in 1..4
        /// @param rho   weight of time, finite and >= 0 (rho = 0: the infimum is 0, reached as T -> inf)
        /// @param vMax  speed limit for T_min, > 0; +infinity means no limit (T_min = 0)
        /// @throws std::invalid_argument naming the offending argument
        Lqmt(unsigned int order, double rho, double vMax);

        unsigned int order() const { return order_; }
        double rho() const { return rho_; }
        double vMax() const { return vMax_; }

        /// @param fixed number of target derivatives prescribed besides position, 0..order-1
        ///        (0: only position, e.g. a goal with free velocity; order-1: the whole state)
        LqmtSolution solve(const FlatState &from, const FlatState &to, unsigned int fixed) const;
        double cost(const FlatState &from, const FlatState &to, unsigned int fixed) const
        {
            return solve(from, to, fixed).cost;
        }
        /// J_u(T): the minimum effort in exactly T > 0 seconds.
        double effort(const FlatState &from, const FlatState &to, unsigned int fixed, double T) const;
        /// |dp|_inf / v_max.
        double minimumDuration(const FlatState &from, const FlatState &to) const;

    private:
        struct Term
        {
            unsigned int n;  // power of 1/T
            unsigned int i, j;
            double w;
        };
        /// c_n for n = 1..2k-1 (index n).
        std::array<double, 2 * kMaxOrder> coefficients(const FlatState &from, const FlatState &to,
                                                       unsigned int fixed) const;

        unsigned int order_;
        double rho_;
        double vMax_;
        std::array<std::vector<Term>, kMaxOrder> terms_;  // per number of fixed derivatives
    };
}  // namespace flatlattice
