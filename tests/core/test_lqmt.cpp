#include "flatlattice/core/ControlSet.h"
#include "flatlattice/core/Lqmt.h"
#include "flatlattice/core/Primitive.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <queue>
#include <stdexcept>

using flatlattice::FlatState;
using flatlattice::Lqmt;
using flatlattice::Vec3;

namespace
{
    double factorial(int n)
    {
        double f = 1.0;
        for (int i = 2; i <= n; ++i)
            f *= i;
        return f;
    }

    /// Oracle independent of the sympy table: the minimum-energy control of a chain of k
    /// integrators, J = e^T (C W C^T)^{-1} e with the controllability Gramian W(T), per axis.
    double gramianEffort(unsigned int k, unsigned int fixed, const FlatState &from, const FlatState &to, double T)
    {
        const int n = static_cast<int>(k);
        Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(n, n), W(n, n);
        for (int i = 0; i < n; ++i)
            for (int j = i; j < n; ++j)
                Phi(i, j) = std::pow(T, j - i) / factorial(j - i);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
            {
                // int_0^T (T-s)^a (T-s)^b / (a! b!) ds, a = k-1-i, b = k-1-j
                const int a = n - 1 - i, b = n - 1 - j;
                W(i, j) = std::pow(T, a + b + 1) / ((a + b + 1) * factorial(a) * factorial(b));
            }
        const int rows = static_cast<int>(fixed) + 1;
        double J = 0.0;
        for (int axis = 0; axis < 3; ++axis)
        {
            Eigen::VectorXd x0(n), x1(rows);
            for (int m = 0; m < n; ++m)
                x0[m] = from.d[m][axis];
            for (int m = 0; m < rows; ++m)
                x1[m] = to.d[m][axis];
            const Eigen::VectorXd e = x1 - (Phi * x0).head(rows);
            const Eigen::MatrixXd G = W.topLeftCorner(rows, rows);
            J += e.dot(G.ldlt().solve(e));
        }
        return J;
    }

    /// Numeric minimisation of J(T) + rho T over T >= T_min: a log-spaced scan, then golden-section
    /// refinement of every local minimum of the scan (J + rho T may have several).
    template <typename F>
    double numericMinimumOf(const F &f, double tMin)
    {
        const double lo = std::max(tMin, 1e-4), hi = 1e4;
        constexpr int kScan = 1500;
        const double ratio = std::pow(hi / lo, 1.0 / kScan);
        std::vector<double> Ts(kScan + 1), values(kScan + 1);
        for (int i = 0; i <= kScan; ++i)
        {
            Ts[i] = lo * std::pow(ratio, i);
            values[i] = f(Ts[i]);
        }
        double best = *std::min_element(values.begin(), values.end());
        const double g = (std::sqrt(5.0) - 1.0) / 2.0;
        for (int i = 0; i <= kScan; ++i)
        {
            const bool localMin = (i == 0 || values[i] <= values[i - 1]) && (i == kScan || values[i] <= values[i + 1]);
            if (!localMin)
                continue;
            double a = std::max(lo, Ts[i] / ratio), b = std::min(hi, Ts[i] * ratio);
            for (int it = 0; it < 100; ++it)
            {
                const double c = b - g * (b - a), d = a + g * (b - a);
                if (f(c) < f(d))
                    b = d;
                else
                    a = c;
            }
            best = std::min(best, f(0.5 * (a + b)));
        }
        return best;
    }
    double numericMinimum(const Lqmt &lqmt, const FlatState &from, const FlatState &to, unsigned int fixed)
    {
        return numericMinimumOf([&](double T) { return lqmt.effort(from, to, fixed, T) + lqmt.rho() * T; },
                                lqmt.minimumDuration(from, to));
    }

}  // namespace

TEST(Lqmt, EffortMatchesTheGramianOracle)
{
    flatlattice::test::Random rng;
    for (unsigned int k = 1; k <= 4; ++k)
        for (unsigned int fixed = 0; fixed < k; ++fixed)
        {
            const Lqmt lqmt(k, 1.0, 1.0);
            for (int trial = 0; trial < 500; ++trial)
            {
                const FlatState from = rng.state(k, 3), to = rng.state(k, 3);
                const double T = rng.uniform(0.3, 5.0);
                const double oracle = gramianEffort(k, fixed, from, to, T);
                EXPECT_NEAR(lqmt.effort(from, to, fixed, T), oracle, 1e-7 * (1.0 + oracle))
                    << "k " << k << " fixed " << fixed << " T " << T;
            }
        }
}

TEST(Lqmt, MatchesTheReferenceClosedForms)
{
    // formulas.md: velocity control H = 2 sqrt(rho) |dp| when T_min does not bind
    FlatState from, to;
    to.p() = Vec3(3.0, -4.0, 0.0);
    const Lqmt vel(1, 10.0, 1e6);
    EXPECT_NEAR(vel.cost(from, to, 0), 2.0 * std::sqrt(10.0) * 5.0, 1e-9);
    EXPECT_NEAR(vel.solve(from, to, 0).duration, 5.0 / std::sqrt(10.0), 1e-9);
    // ... and with the speed limit binding, T = T_min = |dp|_inf / v_max (less the 1e-12 relative
    // margin for rounding)
    const Lqmt slow(1, 10.0, 1.0);
    EXPECT_NEAR(slow.solve(from, to, 0).duration, 4.0, 1e-11);
    EXPECT_NEAR(slow.cost(from, to, 0), 25.0 / 4.0 + 40.0, 1e-9);
    // acceleration control, target velocity fixed, at T = 2
    from.v() = Vec3(1.0, 0.5, -0.25);
    to.v() = Vec3(-0.5, 1.0, 0.0);
    const Vec3 dp = to.p() - from.p(), v0 = from.v(), v1 = to.v();
    const double T = 2.0;
    const double expected = 12 * dp.squaredNorm() / std::pow(T, 3) - 12 * (v0 + v1).dot(dp) / (T * T) +
                            4 * (v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm()) / T;
    EXPECT_NEAR(Lqmt(2, 1.0, 1.0).effort(from, to, 1, T), expected, 1e-12 * expected);
}

// Oracle: numeric minimisation of the same function over T >= T_min, 10,000 cases per order.
TEST(Lqmt, ClosedFormMinimumAgreesWithNumericMinimisation)
{
    flatlattice::test::Random rng;
    constexpr int kCasesPerOrder = 10000;
    for (unsigned int k = 1; k <= 4; ++k)
    {
        int failures = 0;
        for (int trial = 0; trial < kCasesPerOrder && failures < 5; ++trial)
        {
            const unsigned int fixed = rng.integer(0, static_cast<int>(k) - 1);
            const double rho = std::pow(10.0, rng.uniform(-2.0, 4.0));
            const double vMax =
                rng.integer(0, 3) == 0 ? std::numeric_limits<double>::infinity() : rng.uniform(0.5, 5.0);
            const Lqmt lqmt(k, rho, vMax);
            const unsigned int dim = rng.integer(2, 3);
            // scales over three decades: the roots' bound (Lqmt.cpp) doubles or halves its way there
            const double scale = 3.0 * std::pow(10.0, rng.uniform(-1.5, 1.5));
            const FlatState from = rng.state(k, dim, scale), to = rng.state(k, dim, scale);
            const auto sol = lqmt.solve(from, to, fixed);
            const double numeric = numericMinimum(lqmt, from, to, fixed);
            ASSERT_TRUE(std::isfinite(sol.cost));
            EXPECT_GE(sol.duration, lqmt.minimumDuration(from, to));
            EXPECT_NEAR(sol.cost, lqmt.effort(from, to, fixed, sol.duration) + rho * sol.duration,
                        1e-9 * (1.0 + sol.cost));
            // never above the numeric minimum (beyond rounding), never meaningfully below it
            if (sol.cost > numeric * (1.0 + 1e-9) + 1e-12 || sol.cost < numeric * (1.0 - 1e-6))
            {
                ++failures;
                ADD_FAILURE() << "k " << k << " fixed " << fixed << " rho " << rho << " closed " << sol.cost
                              << " numeric " << numeric;
            }
        }
    }
}

namespace
{
    /// Exact key of a lattice state: the values rounded to 1e-9 (the lattice values are sums of
    /// a few rationals, so distinct states differ by far more).
    std::vector<long long> key(const FlatState &s, unsigned int order)
    {
        std::vector<long long> k;
        for (unsigned int m = 0; m < order; ++m)
            for (int i = 0; i < 2; ++i)
                k.push_back(std::llround(s.d[m][i] * 1e9));
        return k;
    }
}  // namespace

// Admissibility: on small planar lattices with limits enforced, the LQMT cost from the start never
// exceeds the optimal lattice cost (Dijkstra) to any reached state, with the target's
// derivatives fixed or free.
TEST(Lqmt, NeverExceedsTheLatticeCostToGo)
{
    struct Case
    {
        unsigned int order;
        double tau, uMax, rho, vMax, aMax;
        FlatState start;
    };
    FlatState moving;
    moving.v() = Vec3(0.5, -0.5, 0.0);
    const std::vector<Case> cases = {
        {1, 0.5, 1.0, 1.0, 1.0, 1.0, FlatState{}}, {1, 0.5, 2.0, 10.0, 2.0, 1.0, FlatState{}},
        {2, 0.5, 1.0, 1.0, 1.0, 1.0, FlatState{}}, {2, 1.0, 1.0, 10.0, 1.5, 1.0, moving},
        {3, 0.5, 1.0, 1.0, 1.0, 1.0, FlatState{}}, {3, 0.5, 2.0, 10.0, 2.0, 1.0, moving},
        {4, 0.5, 2.0, 1.0, 2.0, 2.0, FlatState{}},
    };
    for (const Case &c : cases)
    {
        const flatlattice::ControlSet U(2, c.uMax, 1);
        const Lqmt lqmt(c.order, c.rho, c.vMax);
        // with the acceleration bound the lattice keeps too: |u| <= u_max for acceleration control,
        // the a_max check above it (velocity control: none, Lqmt ignores it)
        const double aBound = c.order == 2 ? c.uMax : c.order >= 3 ? c.aMax : 0.5;
        const Lqmt limited(c.order, c.rho, Vec3::Constant(c.vMax), Vec3::Constant(aBound));
        int tighter = 0;
        std::map<std::vector<long long>, double> best;
        using Item = std::pair<double, std::vector<long long>>;
        std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
        std::map<std::vector<long long>, FlatState> states;
        best[key(c.start, c.order)] = 0.0;
        states[key(c.start, c.order)] = c.start;
        open.push({0.0, key(c.start, c.order)});
        int expanded = 0, checked = 0;
        constexpr int kExpansions = 3000;
        while (!open.empty() && expanded < kExpansions)
        {
            const auto [g, k] = open.top();
            open.pop();
            if (g > best[k])
                continue;
            ++expanded;
            const FlatState s = states[k];
            if (expanded > 1)
            {
                for (unsigned int fixed = 0; fixed < c.order; ++fixed)
                {
                    const double h = lqmt.cost(c.start, s, fixed);
                    EXPECT_LE(h, g * (1.0 + 1e-9) + 1e-9) << "order " << c.order << " fixed " << fixed;
                    const double hl = limited.cost(c.start, s, fixed);
                    EXPECT_LE(hl, g * (1.0 + 1e-9) + 1e-9) << "order " << c.order << " fixed " << fixed;
                    tighter += hl > h * (1.0 + 1e-6);
                    ++checked;
                }
                // the goal-region bounds, and rho times the duration bound, to boxes and balls that
                // hold s: never above the cost of reaching s
                for (double h : {0.0, 0.3})
                {
                    const double at = g * (1.0 + 1e-9) + 1e-9;
                    EXPECT_LE(limited.costToBox(c.start, s.p(), h, 2), at) << "order " << c.order;
                    EXPECT_LE(limited.costToBall(c.start, s.p(), h), at) << "order " << c.order;
                    EXPECT_LE(c.rho * limited.timeToBox(c.start, s.p(), h, 2), at) << "order " << c.order;
                }
            }
            for (const Vec3 &u : U.inputs())
            {
                const flatlattice::Primitive p(s, u, c.tau, c.order, 2);
                if (c.order >= 2 && p.maxAbs(1).maxCoeff() > c.vMax)
                    continue;
                if (c.order == 1 && u.cwiseAbs().maxCoeff() > c.vMax)
                    continue;
                if (c.order >= 3 && p.maxAbs(2).maxCoeff() > c.aMax)
                    continue;
                const FlatState e = p.end();
                const auto ek = key(e, c.order);
                const double ng = g + p.cost(c.rho);
                auto it = best.find(ek);
                if (it == best.end() || ng < it->second)
                {
                    best[ek] = ng;
                    states[ek] = e;
                    open.push({ng, ek});
                }
            }
        }
        EXPECT_EQ(expanded, kExpansions);
        EXPECT_GT(checked, 1000);
        if (c.order == 2)  // (at higher orders the short searches here never reach where it binds)
        {
            EXPECT_GT(tighter, 0) << "order " << c.order << ": the acceleration bound never raised the cost";
        }
    }
}

TEST(Lqmt, TimeToBoxIsTheLeastDurationWithinTheLimits)
{
    // Oracle: simulation. Per axis the trajectory that accelerates at a_max towards the target until
    // v_max and then cruises, integrated in small steps, arrives when the bound says (tight); random
    // trajectories within the limits (piecewise-constant accelerations, clipped at the speed limit)
    // never arrive before it (admissible).
    flatlattice::test::Random rng(4242);
    const double dt = 1e-4;
    for (int trial = 0; trial < 200; ++trial)
    {
        const unsigned int order = static_cast<unsigned int>(rng.integer(2, 4));
        const double V = rng.uniform(0.5, 3.0), A = rng.uniform(0.3, 4.0);
        const Lqmt lqmt(order, 10.0, Vec3::Constant(V), Vec3::Constant(A));
        FlatState from;
        from.p() = rng.vector(3.0, 3);
        from.v() = rng.vector(V, 3);
        const Vec3 centre = from.p() + rng.vector(6.0, 3);
        const double h = rng.uniform(0.0, 0.5);
        const double bound = lqmt.timeToBox(from, centre, h, 3);
        ASSERT_GE(bound, 0.0);
        // the fastest arrival, axis by axis (each axis moves alone)
        double fastest = 0.0;
        for (int a = 0; a < 3; ++a)
        {
            const double d = std::abs(centre[a] - from.p()[a]) - h;
            if (d <= 0.0)
                continue;
            double x = 0.0, v = std::copysign(1.0, centre[a] - from.p()[a]) * from.v()[a], t = 0.0;
            while (x < d)
            {
                const double vNext = std::min(V, v + A * dt);
                x += 0.5 * (v + vNext) * dt;
                v = vNext;
                t += dt;
            }
            fastest = std::max(fastest, t);
        }
        EXPECT_NEAR(bound, fastest, 2 * dt) << "trial " << trial;
        // random trajectories within the limits, in the box only after the bound
        const double step = 1e-3;
        for (int k = 0; k < 5; ++k)
        {
            Vec3 x = from.p(), v = from.v(), acc = Vec3::Zero();
            int n = 0;
            for (double t = 0.0; t < bound - 2 * step; t += step, ++n)
            {
                if (n % 50 == 0)  // a new acceleration every 0.05 s, mostly towards the centre
                    acc = rng.vector(A, 3) + 0.5 * A * (centre - x).cwiseSign();
                const Vec3 a = acc.cwiseMax(-A).cwiseMin(A);
                const Vec3 vNext = (v + a * step).cwiseMax(-V).cwiseMin(V);
                x += 0.5 * (v + vNext) * step;
                v = vNext;
                ASSERT_GT((x - centre).cwiseAbs().maxCoeff(), h) << "trial " << trial << " at t = " << t;
            }
        }
    }
    // velocity control: the velocity jumps, so only the speed bounds the duration
    const Lqmt velocity(1, 10.0, Vec3::Constant(2.0), Vec3::Constant(0.1));
    FlatState from;
    EXPECT_NEAR(velocity.timeToBox(from, Vec3(3.0, -5.0, 0.0), 1.0, 2), 2.0, 1e-8);
    // inside the box, and no limits at all: 0
    EXPECT_EQ(velocity.timeToBox(from, Vec3(0.5, -0.5, 0.0), 1.0, 2), 0.0);
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(Lqmt(3, 10.0, Vec3::Constant(inf), Vec3::Constant(inf)).timeToBox(from, Vec3(9, 9, 9), 0.5, 3), 0.0);
    EXPECT_THROW(Lqmt(2, 1.0, Vec3(1, 1, 0), Vec3::Ones()), std::invalid_argument);
    EXPECT_THROW(Lqmt(2, 1.0, Vec3::Ones(), Vec3(1, -1, 1)), std::invalid_argument);
}

TEST(Lqmt, RejectsBadArguments)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(Lqmt(0, 1.0, 1.0), std::invalid_argument);
    EXPECT_THROW(Lqmt(5, 1.0, 1.0), std::invalid_argument);
    EXPECT_THROW(Lqmt(2, -1.0, 1.0), std::invalid_argument);
    EXPECT_THROW(Lqmt(2, nan, 1.0), std::invalid_argument);
    EXPECT_THROW(Lqmt(2, 1.0, 0.0), std::invalid_argument);
    EXPECT_THROW(Lqmt(2, 1.0, nan), std::invalid_argument);
    const Lqmt lqmt(2, 1.0, 1.0);
    EXPECT_THROW(lqmt.cost(FlatState{}, FlatState{}, 2), std::invalid_argument);
    EXPECT_THROW(lqmt.effort(FlatState{}, FlatState{}, 0, 0.0), std::invalid_argument);
    // degenerate but valid: same state, zero cost; rho = 0, zero cost in the limit
    EXPECT_EQ(lqmt.cost(FlatState{}, FlatState{}, 1), 0.0);
    FlatState to;
    to.p() = Vec3(1.0, 0.0, 0.0);
    EXPECT_EQ(Lqmt(3, 0.0, 1.0).cost(FlatState{}, to, 2), 0.0);
}

TEST(Lqmt, CostToBallIsBelowTheCostToEveryPointOfTheBall)
{
    // Oracle: the point-target LQMT cost to many points of the ball (surface and inside); the
    // ball bound must not exceed any of them, and for velocity control it equals their minimum
    // without a speed limit (the drift is zero, so Young's inequality is tight; a speed limit's
    // T_min is relaxed over the ball's bounding box, so it may then lie below).
    flatlattice::test::Random rng(808);
    for (unsigned int order = 1; order <= 4; ++order)
    {
        const Lqmt lqmt(order, rng.uniform(1.0, 100.0),
                        order == 1 ? std::numeric_limits<double>::infinity() : rng.uniform(1.0, 5.0));
        double ratioSum = 0.0;
        int ratios = 0;
        for (int trial = 0; trial < 150; ++trial)
        {
            FlatState from = rng.state(order, 3, 1.5);
            const Vec3 centre = from.p() + rng.vector(4.0, 3);
            const double r = rng.uniform(0.05, 1.5);
            const double bound = lqmt.costToBall(from, centre, r);
            ASSERT_GE(bound, 0.0);
            double best = std::numeric_limits<double>::infinity();
            for (int i = 0; i < 600; ++i)
            {
                Vec3 dir = rng.vector(1.0, 3);
                if (dir.norm() < 1e-6)
                    continue;
                dir.normalize();
                FlatState q;
                q.p() = centre + dir * r * (i % 3 == 0 ? rng.uniform(0.0, 1.0) : 1.0);
                best = std::min(best, lqmt.cost(from, q, 0));
            }
            // the nearest point of the ball, the best target for velocity control
            const Vec3 dp = centre - from.p();
            FlatState nearest;
            nearest.p() = dp.norm() > r ? Vec3(from.p() + dp * (1.0 - r / dp.norm())) : from.p();
            best = std::min(best, lqmt.cost(from, nearest, 0));
            ASSERT_LE(bound, best * (1 + 1e-9) + 1e-9) << "order " << order << " trial " << trial;
            if (order == 1)
            {
                EXPECT_NEAR(bound, best, 1e-9 * (1 + best));
            }
            if (best > 0.0)
            {
                ratioSum += bound / best;
                ++ratios;
            }
        }
        // how tight it is (reported, not asserted: Young's inequality is loose where the drift moves far)
        std::printf("order %u: the ball bound is on average %.0f %% of the best sampled target's cost\n", order,
                    100 * ratioSum / std::max(1, ratios));
    }
    EXPECT_EQ(Lqmt(2, 10, 2).costToBall(FlatState{}, Vec3(0.1, 0, 0), 0.5), 0.0);  // inside
    EXPECT_THROW(Lqmt(2, 10, 2).costToBall(FlatState{}, Vec3::Ones(), -0.1), std::invalid_argument);
}

TEST(Lqmt, CostToBoxIsBelowTheExactBoxCost)
{
    // Oracle: the exact LQMT cost to the box, numerically minimised over T >= T_min: per axis the
    // free-end effort to the nearest point of its slab, w_k (|c_a - d_a(T)| - h)_+^2 / T^{2k-1},
    // d(T) the zero-input drift. The bound must never exceed it, and it must be tighter on average
    // than the ball circumscribing the box (what the planner used before).
    flatlattice::test::Random rng(809);
    for (unsigned int order = 1; order <= 4; ++order)
    {
        const double rho = rng.uniform(1.0, 100.0);
        const double vMax = order == 1 ? std::numeric_limits<double>::infinity() : rng.uniform(1.0, 5.0);
        const Lqmt lqmt(order, rho, vMax);
        const double w =
            (2.0 * order - 1.0) * factorial(static_cast<int>(order) - 1) * factorial(static_cast<int>(order) - 1);
        double boxSum = 0.0, ballSum = 0.0;
        int ratios = 0;
        for (int trial = 0; trial < 200; ++trial)
        {
            const unsigned int dim = rng.integer(2, 3);
            const FlatState from = rng.state(order, dim, 1.5);
            Vec3 centre = from.p() + rng.vector(4.0, dim);
            if (trial % 4 == 0)
                centre[0] = from.p()[0] + rng.uniform(-0.3, 0.3);  // one axis inside its slab
            const double h = rng.uniform(0.05, 1.5);
            const double bound = lqmt.costToBox(from, centre, h, dim);
            ASSERT_GE(bound, 0.0);
            auto drift = [&](double T)
            {
                Vec3 d = from.p();
                for (unsigned int m = 1; m < order; ++m)
                    d += from.d[m] * std::pow(T, m) / factorial(static_cast<int>(m));
                return d;
            };
            auto exact = [&](double T)
            {
                const Vec3 d = drift(T);
                double e = 0.0;
                for (unsigned int a = 0; a < dim; ++a)
                    e += std::pow(std::max(0.0, std::abs(centre[a] - d[a]) - h), 2);
                return w * e / std::pow(T, 2 * order - 1) + rho * T;
            };
            double far = 0.0;
            for (unsigned int a = 0; a < dim; ++a)
                far = std::max(far, std::abs(centre[a] - from.p()[a]));
            const double tMin = std::isinf(vMax) ? 0.0 : std::max(0.0, far - h) / vMax;
            const double oracle = far <= h ? 0.0 : numericMinimumOf(exact, tMin);
            ASSERT_LE(bound, oracle * (1 + 1e-9) + 1e-9)
                << "order " << order << " trial " << trial << " from " << from.p().transpose() << " centre "
                << centre.transpose() << " h " << h << " dim " << dim << " rho " << rho;
            if (oracle > 0.0)
            {
                boxSum += bound / oracle;
                ballSum += lqmt.costToBall(from, centre, h * std::sqrt(static_cast<double>(dim))) / oracle;
                ++ratios;
            }
        }
        std::printf(
            "order %u: on average the box bound is %.0f %% of the exact box cost, the circumscribed "
            "ball's %.0f %%\n",
            order, 100 * boxSum / ratios, 100 * ballSum / ratios);
        EXPECT_GT(boxSum, ballSum) << "order " << order;
    }
    // a box of half-width 0 is the point: the free-end LQMT cost to it, over the first dim axes only
    for (unsigned int order = 1; order <= 4; ++order)
    {
        const Lqmt lqmt(order, 10.0, 3.0);
        for (int trial = 0; trial < 20; ++trial)
        {
            const FlatState from = rng.state(order, 3, 1.5);
            FlatState to;
            to.p() = from.p() + rng.vector(4.0, 3);
            const double point = lqmt.cost(from, to, 0);
            EXPECT_NEAR(lqmt.costToBox(from, to.p(), 0.0, 3), point, 1e-9 * point);
            FlatState planar = from, planarTo = to;
            for (FlatState *s : {&planar, &planarTo})
                for (Vec3 &d : s->d)
                    d.z() = 0.0;
            const double flat = lqmt.cost(planar, planarTo, 0);
            EXPECT_NEAR(lqmt.costToBox(from, to.p(), 0.0, 2), flat, 1e-9 * flat) << "order " << order;
        }
    }
    EXPECT_EQ(Lqmt(2, 10, 2).costToBox(FlatState{}, Vec3(0.4, -0.4, 9.0), 0.5, 2), 0.0);  // inside (z unused)
    EXPECT_THROW(Lqmt(2, 10, 2).costToBox(FlatState{}, Vec3::Ones(), -0.1, 3), std::invalid_argument);
    EXPECT_THROW(Lqmt(2, 10, 2).costToBox(FlatState{}, Vec3::Ones(), 0.1, 4), std::invalid_argument);
}

TEST(Lqmt, FreeEndEffortWeightIsTheClosedForm)
{
    // from rest, free target derivatives: J(T) = (2k-1) ((k-1)!)^2 |dp|^2 / T^{2k-1}
    const double weights[] = {1.0, 3.0, 20.0, 252.0};
    for (unsigned int order = 1; order <= 4; ++order)
    {
        const Lqmt lqmt(order, 1.0, std::numeric_limits<double>::infinity());
        FlatState to;
        to.p() = Vec3(0.3, -1.2, 2.0);
        const double T = 1.7;
        EXPECT_NEAR(lqmt.effort(FlatState{}, to, 0, T) * std::pow(T, 2 * order - 1) / to.p().squaredNorm(),
                    weights[order - 1], 1e-9);
    }
}

TEST(Lqmt, BoundsGivenTheLeastDurationAreTheSameBitForBit)
{
    // the planner hands costToBox and costToBall the timeToBox it computed for its quick bound
    flatlattice::test::Random rng(811);
    for (unsigned int order = 1; order <= 4; ++order)
    {
        const Lqmt lqmt(order, rng.uniform(1.0, 100.0), Vec3::Constant(rng.uniform(1.0, 5.0)),
                        Vec3::Constant(order >= 2 ? rng.uniform(1.0, 5.0) : std::numeric_limits<double>::infinity()));
        int positive = 0;
        for (int trial = 0; trial < 200; ++trial)
        {
            const unsigned int dim = rng.integer(2, 3);
            const FlatState from = rng.state(order, dim, 1.5);
            const Vec3 centre = from.p() + rng.vector(4.0, dim);
            const double h = trial % 10 == 0 ? 0.0 : rng.uniform(0.05, 1.5);
            const double box = lqmt.costToBox(from, centre, h, dim);
            EXPECT_EQ(lqmt.costToBox(from, centre, h, dim, lqmt.timeToBox(from, centre, h, dim)), box);
            const double ball = lqmt.costToBall(from, centre, h);
            EXPECT_EQ(lqmt.costToBall(from, centre, h, lqmt.timeToBox(from, centre, h, 3)), ball);
            positive += box > 0.0 && ball > 0.0;
        }
        EXPECT_GT(positive, 150) << "order " << order;
    }
}
