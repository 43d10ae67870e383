#include "flatlattice/core/Lqmt.h"

#include "core/Roots.h"
#include "core/Validate.h"
#include "flatlattice/core/Polynomial.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace flatlattice
{
    namespace
    {
        struct TableRow
        {
            int order, fixed, n, i, j, w;
        };
        /// Below this relative change of distance the drift adds nothing to the ball bound's first try.
        constexpr double kDriftTolerance = 1e-3;
        /// Most choices of Young's parameter tried by costToBall.
        constexpr int kBallRounds = 2;  // a third choice leaves the skir query's expansions unchanged
        /// Most doublings or halvings positiveRootBound tries (2^64 covers any scale of time).
        constexpr int kRootBoundSteps = 64;
        /// timeToBox's relative margin for rounding (as the planner's limit checks allow).
        constexpr double kTimeMargin = 1e-12;
        /// Derived by doc/derivations/lqmt.py; `lqmt.py --check src/core/LqmtTable.inc` runs in ctest.
        constexpr TableRow kTable[] = {
#include "core/LqmtTable.inc"
        };

        /// max over the first `dim` coordinates of |v_a|.
        double maxAbs(const Vec3 &v, unsigned int dim)
        {
            double m = 0.0;
            for (unsigned int a = 0; a < dim; ++a)
                m = std::max(m, std::abs(v[a]));
            return m;
        }

        /// @brief An upper bound on the real roots of p (degree `top`, p[top] > 0), at least `from`
        /// unless no root exceeds `from`; +infinity when none is found.
        ///
        /// No root exceeds an X > 0 with p_top > sum over p_i < 0 of |p_i| / X^{top-i}: each term of
        /// the sum falls as T grows, so p_top T^top outweighs the negative terms at every T >= X.
        /// Doubling or halving from max(from, 1) finds such an X within a factor 2 of the least one
        /// in a few steps. Cauchy's bound 1 + max |p_i / p_top| can be far larger
        /// (a state at rest 30 m from the goal, acceleration control, rho = 10: 811 against a root
        /// at 5.3), and Newton's method then starts far from the roots.
        double positiveRootBound(const double *p, unsigned int top, double from)
        {
            auto outweighs = [&](double X)
            {
                const double inv = 1.0 / X;
                double negative = 0.0;  // sum_i |p_i^-| / X^{top-i}, by Horner in 1/X from p_0 up
                for (unsigned int i = 0; i < top; ++i)
                    negative = (negative + std::max(0.0, -p[i])) * inv;
                return p[top] > negative;
            };
            double X = std::max(from, 1.0);
            if (outweighs(X))
            {
                for (int step = 0; step < kRootBoundSteps && X > from && outweighs(0.5 * X); ++step)
                    X *= 0.5;
                return X;
            }
            for (int step = 0; step < kRootBoundSteps; ++step)
            {
                X *= 2.0;
                if (outweighs(X))
                    return X;
            }
            return std::numeric_limits<double>::infinity();
        }

        /// The least time to move d > 0 along one axis from velocity v0 (towards d) with |v| <= V and
        /// |a| <= A (either may be infinite): accelerate at A until V, then cruise.
        double leastTime(double d, double v0, double V, double A)
        {
            if (std::isinf(V) && std::isinf(A))
                return 0.0;
            v0 = std::min(v0, V);  // (a start beyond the limit by rounding)
            if (std::isinf(A))
                return d / V;
            // while accelerating: v0 t + A t^2 / 2 = d, written without cancellation
            const double accelerating = 2.0 * d / (v0 + std::sqrt(v0 * v0 + 2.0 * A * d));
            if (std::isinf(V))
                return accelerating;
            const double reach = (V * V - v0 * v0) / (2.0 * A);  // covered before V is reached
            return d <= reach ? accelerating : (V - v0) / A + (d - reach) / V;
        }
    }  // namespace

    Lqmt::Lqmt(unsigned int order, double rho, double vMax)
      : Lqmt(order, rho, Vec3::Constant(vMax), Vec3::Constant(std::numeric_limits<double>::infinity()))
    {
    }

    Lqmt::Lqmt(unsigned int order, double rho, const Vec3 &vMax, const Vec3 &aMax)
      : order_(order), rho_(rho), vMax_(vMax), aMax_(aMax)
    {
        detail::requireRange("order", order, 1, kMaxOrder);
        detail::requireNonNegative("rho", rho);
        for (int a = 0; a < 3; ++a)
        {
            if (std::isnan(vMax[a]) || vMax[a] <= 0.0)
                detail::fail("v_max", "> 0 (or +infinity for no limit)", vMax[a]);
            if (std::isnan(aMax[a]) || aMax[a] <= 0.0)
                detail::fail("a_max", "> 0 (or +infinity for no limit)", aMax[a]);
        }
        finiteLimits_ = vMax.allFinite() && aMax.allFinite();
        for (int a = 0; a < 3; ++a)
        {
            inverseV_[a] = 1.0 / vMax[a];
            halfInverseA_[a] = 0.5 / aMax[a];
        }
        for (const TableRow &r : kTable)
            if (static_cast<unsigned int>(r.order) == order)
                terms_[static_cast<std::size_t>(r.fixed)].push_back(
                    {static_cast<unsigned int>(r.n), static_cast<unsigned int>(r.i), static_cast<unsigned int>(r.j),
                     static_cast<double>(r.w)});
    }

    double Lqmt::minimumDuration(const FlatState &from, const FlatState &to) const
    {
        return timeToBox(from, to.p(), 0.0, 3);
    }

    double Lqmt::timeToBox(const FlatState &from, const Vec3 &centre, double halfWidth, unsigned int dim) const
    {
        double T = 0.0;
        if (order_ >= 2 && finiteLimits_)
        {
            // both limits finite on every axis (the planner's case): leastTime with the
            // reciprocals of the limits, one division and one root per axis
            for (unsigned int a = 0; a < dim; ++a)
            {
                const double dp = centre[a] - from.p()[a];
                const double d = std::abs(dp) - halfWidth;
                if (!(d > 0.0))
                    continue;
                const double V = vMax_[a], A = aMax_[a];
                const double v0 = std::min(std::copysign(1.0, dp) * from.d[1][a], V);
                const double reach = (V * V - v0 * v0) * halfInverseA_[a];  // covered before V is reached
                const double t = d <= reach ? 2.0 * d / (v0 + std::sqrt(v0 * v0 + 2.0 * A * d))
                                            : (V - v0) * 2.0 * halfInverseA_[a] + (d - reach) * inverseV_[a];
                T = std::max(T, t);
            }
            return T * (1.0 - kTimeMargin);
        }
        for (unsigned int a = 0; a < dim; ++a)
        {
            const double dp = centre[a] - from.p()[a];
            const double d = std::abs(dp) - halfWidth;
            if (d > 0.0)
            {
                // (velocity control: the velocity is the input and jumps, so no acceleration bound)
                const bool smooth = order_ >= 2;
                const double v0 = smooth ? std::copysign(1.0, dp) * from.d[1][a] : 0.0;
                T = std::max(T,
                             leastTime(d, v0, vMax_[a], smooth ? aMax_[a] : std::numeric_limits<double>::infinity()));
            }
        }
        return T * (1.0 - kTimeMargin);
    }

    std::array<double, 2 * kMaxOrder> Lqmt::coefficients(const FlatState &from, const FlatState &to,
                                                         unsigned int fixed) const
    {
        detail::requireRange("fixed target derivatives", fixed, 0, order_ - 1);
        // z = (dp, from.d[1..k-1], to.d[1..fixed])
        std::array<Vec3, 2 * kMaxOrder> z;
        z[0] = to.p() - from.p();
        unsigned int count = 1;
        for (unsigned int m = 1; m < order_; ++m)
            z[count++] = from.d[m];
        for (unsigned int m = 1; m <= fixed; ++m)
            z[count++] = to.d[m];
        std::array<double, 2 * kMaxOrder> c{};
        for (const Term &t : terms_[fixed])
            c[t.n] += t.w * z[t.i].dot(z[t.j]);
        return c;
    }

    double Lqmt::effort(const FlatState &from, const FlatState &to, unsigned int fixed, double T) const
    {
        detail::requirePositive("T", T);
        const auto c = coefficients(from, to, fixed);
        double J = 0.0;
        for (unsigned int n = 2 * order_ - 1; n >= 1; --n)
            J = (J + c[n]) / T;
        return J;
    }

    LqmtSolution Lqmt::solve(const FlatState &from, const FlatState &to, unsigned int fixed) const
    {
        return minimize(coefficients(from, to, fixed), minimumDuration(from, to));
    }

    double Lqmt::costToBall(const FlatState &from, const Vec3 &centre, double radius) const
    {
        detail::requireNonNegative("goal radius", radius);
        return costToBall(from, centre, radius, timeToBox(from, centre, radius, 3));
    }

    double Lqmt::costToBall(const FlatState &from, const Vec3 &centre, double radius, double tMin) const
    {
        detail::requireNonNegative("goal radius", radius);
        const Vec3 dp = centre - from.p();
        const double e0 = dp.norm();
        if (e0 <= radius)
            return 0.0;
        FlatState target;
        target.p() = centre;
        const auto c = coefficients(from, target, 0);
        if (radius == 0.0)
            return minimize(c, tMin).cost;
        const double w = freeEndWeight();
        // The bound for one e > 0: c_{2k-1} lowered by (1 + 1/e) w r^2, everything over 1 + e.
        auto bound = [&](double e)
        {
            auto ce = c;
            ce[2 * order_ - 1] -= (1.0 + 1.0 / e) * w * radius * radius;
            for (double &cn : ce)
                cn /= 1.0 + e;
            return minimize(ce, tMin);
        };
        // Every e gives a valid bound; two choices, the better kept: tight at the start's distance
        // from the centre, then tight at the distance of the drift (the zero-input motion) at the
        // duration that minimised the first bound.
        LqmtSolution current = bound(radius / (e0 - radius));
        double best = std::max(0.0, current.cost), x = e0;
        for (int round = 1; round < kBallRounds && order_ >= 2; ++round)
        {
            if (!std::isfinite(current.duration) || current.duration <= 0.0)
                break;
            const double d = (centre - driftAt(from, current.duration)).norm();
            if (d <= radius || std::abs(d - x) <= kDriftTolerance * x)
                break;
            x = d;
            current = bound(radius / (d - radius));
            best = std::max(best, current.cost);
        }
        return best;
    }

    double Lqmt::costToBox(const FlatState &from, const Vec3 &centre, double halfWidth, unsigned int dim) const
    {
        detail::requireNonNegative("goal half-width", halfWidth);
        detail::requireRange("dimension", dim, 1, 3);
        return costToBox(from, centre, halfWidth, dim, timeToBox(from, centre, halfWidth, dim));
    }

    double Lqmt::costToBox(const FlatState &from, const Vec3 &centre, double halfWidth, unsigned int dim,
                           double tMin) const
    {
        detail::requireNonNegative("goal half-width", halfWidth);
        detail::requireRange("dimension", dim, 1, 3);
        const Vec3 dp = centre - from.p();
        const double far = maxAbs(dp, dim);
        if (far <= halfWidth)
            return 0.0;
        // per axis a: c^a_n, the coefficients of |c_a - d_a(T)|^2 (times w) over T^{2k-1}
        std::array<Vec3, 2 * kMaxOrder> z;
        z[0] = dp;
        for (unsigned int m = 1; m < order_; ++m)
            z[m] = from.d[m];
        std::array<Vec3, 2 * kMaxOrder> perAxis;
        perAxis.fill(Vec3::Zero());  // (Eigen's default constructor leaves them uninitialised)
        for (const Term &t : terms_[0])
            perAxis[t.n] += t.w * z[t.i].cwiseProduct(z[t.j]);
        if (halfWidth == 0.0)
        {
            // the point target in the first dim coordinates: the exact free-end LQMT cost
            std::array<double, 2 * kMaxOrder> c{};
            for (unsigned int n = 1; n < 2 * order_; ++n)
                for (unsigned int a = 0; a < dim; ++a)
                    c[n] += perAxis[n][a];
            return minimize(c, tMin).cost;
        }
        const double w = freeEndWeight();
        const double r2 = halfWidth * halfWidth;
        // The bound for one e_a > 0 per axis (e_a = +infinity drops the axis): per axis Young's
        // inequality, as in costToBall.
        auto bound = [&](const Vec3 &e, const std::array<bool, 3> &use)
        {
            std::array<double, 2 * kMaxOrder> ce{};
            for (unsigned int a = 0; a < dim; ++a)
            {
                if (!use[a])
                    continue;
                const double scale = 1.0 / (1.0 + e[a]);
                for (unsigned int n = 1; n < 2 * order_; ++n)
                    ce[n] += perAxis[n][a] * scale;
                ce[2 * order_ - 1] -= (1.0 + 1.0 / e[a]) * w * r2 * scale;
            }
            return minimize(ce, tMin);
        };
        // first tight at the start's per-axis distances, then at the drift's at the duration that
        // minimised the first bound (axes within their slab there are dropped)
        auto choose = [&](const Vec3 &x, Vec3 &e, std::array<bool, 3> &use)
        {
            bool any = false;
            for (unsigned int a = 0; a < dim; ++a)
            {
                use[a] = x[a] > halfWidth;
                e[a] = use[a] ? halfWidth / (x[a] - halfWidth) : 0.0;
                any = any || use[a];
            }
            return any;
        };
        Vec3 x = dp.cwiseAbs(), e;
        std::array<bool, 3> use{};
        choose(x, e, use);  // some axis is farther than the half-width (tested above)
        LqmtSolution current = bound(e, use);
        double best = std::max(0.0, current.cost);
        for (int round = 1; round < kBallRounds && order_ >= 2; ++round)
        {
            if (!std::isfinite(current.duration) || current.duration <= 0.0)
                break;
            const Vec3 drift = driftAt(from, current.duration);
            const Vec3 d = (centre - drift).cwiseAbs();
            if (maxAbs(d - x, dim) <= kDriftTolerance * maxAbs(x, dim) || !choose(d, e, use))
                break;
            x = d;
            current = bound(e, use);
            best = std::max(best, current.cost);
        }
        return best;
    }

    double Lqmt::freeEndWeight() const
    {
        double factorial = 1.0;  // (k-1)!
        for (unsigned int i = 2; i < order_; ++i)
            factorial *= static_cast<double>(i);
        return static_cast<double>(2 * order_ - 1) * factorial * factorial;
    }

    Vec3 Lqmt::driftAt(const FlatState &from, double T) const
    {
        Vec3 drift = from.p();
        double f = 1.0;
        for (unsigned int m = 1; m < order_; ++m)
        {
            f *= T / static_cast<double>(m);
            drift += from.d[m] * f;
        }
        return drift;
    }

    LqmtSolution Lqmt::minimize(const std::array<double, 2 * kMaxOrder> &c, double tMin) const
    {
        const unsigned int top = 2 * order_ - 1;
        auto costAt = [&](double T)
        {
            double J = 0.0;
            for (unsigned int n = top; n >= 1; --n)
                J = (J + c[n]) / T;
            return J + rho_ * T;
        };
        bool allZero = true;
        for (unsigned int n = 1; n <= top; ++n)
            allZero = allZero && c[n] == 0.0;
        if (allZero)
            return {rho_ * tMin, tMin};
        if (rho_ == 0.0)
            return {0.0, std::numeric_limits<double>::infinity()};
        if (tMin <= 0.0)
        {
            // C(T) -> sign(c_n) infinity as T -> 0 for the highest n with c_n != 0; negative only for
            // the relaxed coefficients of costToBall (an effort is never negative)
            for (unsigned int n = top; n >= 1; --n)
                if (c[n] != 0.0)
                {
                    if (c[n] < 0.0)
                        return {-std::numeric_limits<double>::infinity(), 0.0};
                    break;
                }
        }

        // T^{2k} dC/dT = rho T^{2k} - sum_n n c_n T^{2k-1-n}
        std::array<double, 2 * kMaxOrder + 1> p{};
        p[2 * order_] = rho_;
        for (unsigned int n = 1; n <= top; ++n)
            p[top - n] = -static_cast<double>(n) * c[n];
        const double rootBound = positiveRootBound(p.data(), 2 * order_, tMin);

        LqmtSolution best{std::numeric_limits<double>::infinity(), tMin};
        if (tMin > 0.0)
            best = {costAt(tMin), tMin};
        if (rootBound > tMin)  // (else no stationary point lies beyond tMin: the usual case)
        {
            // Cauchy's bound: every root lies within 1 + max |p_i / p_top|.
            double bound = 0.0;
            for (unsigned int n = 1; n <= top; ++n)
                bound = std::max(bound, std::abs(p[top - n]) / rho_);
            const double hi = std::min(1.0 + bound, rootBound);
            if (!(hi > tMin))
                return best;
            std::array<double, 2 * kMaxOrder + 2> roots;
            const std::size_t n = realRootsOf(p.data(), static_cast<int>(2 * order_), tMin, hi, roots.data());
            for (std::size_t i = 0; i < n; ++i)
                if (roots[i] > 0.0)
                {
                    const double v = costAt(roots[i]);
                    if (v < best.cost)
                        best = {v, roots[i]};
                }
        }
        return best;
    }
}  // namespace flatlattice
