#include "flatlattice/Lqmt.h"

#include "Validate.h"
#include "flatlattice/Polynomial.h"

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
        constexpr int kBallRounds = 2;  // a third changed nothing on the skir query (301 expansions)
        /// Derived by doc/derivations/lqmt.py; `lqmt.py --check src/LqmtTable.inc` runs in ctest.
        constexpr TableRow kTable[] = {
#include "LqmtTable.inc"
        };
    }  // namespace

    Lqmt::Lqmt(unsigned int order, double rho, double vMax) : order_(order), rho_(rho), vMax_(vMax)
    {
        detail::requireRange("order", order, 1, kMaxOrder);
        detail::requireNonNegative("rho", rho);
        if (std::isnan(vMax) || vMax <= 0.0)
            detail::fail("v_max", "> 0 (or +infinity for no limit)", vMax);
        for (const TableRow &r : kTable)
            if (static_cast<unsigned int>(r.order) == order)
                terms_[static_cast<std::size_t>(r.fixed)].push_back(
                    {static_cast<unsigned int>(r.n), static_cast<unsigned int>(r.i), static_cast<unsigned int>(r.j),
                     static_cast<double>(r.w)});
    }

    double Lqmt::minimumDuration(const FlatState &from, const FlatState &to) const
    {
        if (std::isinf(vMax_))
            return 0.0;
        return (to.p() - from.p()).cwiseAbs().maxCoeff() / vMax_;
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
        const Vec3 dp = centre - from.p();
        const double e0 = dp.norm();
        if (e0 <= radius)
            return 0.0;
        FlatState target;
        target.p() = centre;
        const auto c = coefficients(from, target, 0);
        const double tMin = std::isinf(vMax_) ? 0.0 : std::max(0.0, dp.cwiseAbs().maxCoeff() - radius) / vMax_;
        if (radius == 0.0)
            return minimize(c, tMin).cost;
        double factorial = 1.0;  // (k-1)!
        for (unsigned int i = 2; i < order_; ++i)
            factorial *= static_cast<double>(i);
        const double w = static_cast<double>(2 * order_ - 1) * factorial * factorial;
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
            const double T = current.duration;
            Vec3 drift = from.p();
            double f = 1.0;
            for (unsigned int m = 1; m < order_; ++m)
            {
                f *= T / static_cast<double>(m);
                drift += from.d[m] * f;
            }
            const double d = (centre - drift).norm();
            if (d <= radius || std::abs(d - x) <= kDriftTolerance * x)
                break;
            x = d;
            current = bound(radius / (d - radius));
            best = std::max(best, current.cost);
        }
        return best;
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
        double bound = 0.0;
        for (unsigned int n = 1; n <= top; ++n)
        {
            p[top - n] = -static_cast<double>(n) * c[n];
            bound = std::max(bound, std::abs(p[top - n]) / rho_);
        }
        // Cauchy's bound: every root lies within 1 + max |p_i / p_top|.
        const double hi = 1.0 + bound;

        LqmtSolution best{std::numeric_limits<double>::infinity(), tMin};
        if (tMin > 0.0)
            best = {costAt(tMin), tMin};
        if (hi > tMin)
        {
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
