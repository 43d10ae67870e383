#include "flatlattice/core/Polynomial.h"

#include "core/Roots.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace flatlattice
{
    namespace
    {
        constexpr double kEps = std::numeric_limits<double>::epsilon();
        /// Iterations of Newton-bisection; bisection alone halves the bracket, so 200 steps
        /// reach the resolution of doubles from any finite bracket.
        constexpr int kMaxRootIterations = 200;
        /// A critical point counts as a (touching) root when |f| is below this many rounding
        /// errors of the evaluation.
        constexpr double kTouchTolerance = 64.0;
        /// Newton's method has converged when its step is below this many units of x's rounding.
        constexpr double kStepTolerance = 4.0;

        /// Value of c[0] + ... + c[deg] t^deg (Horner).
        double evaluate(const double *c, int deg, double t)
        {
            double v = 0.0;
            for (int i = deg; i >= 0; --i)
                v = v * t + c[i];
            return v;
        }

        /// Bound on the rounding error of evaluating the polynomial at t.
        double evaluationScale(const double *c, int deg, double t)
        {
            double s = 0.0, x = 1.0;
            for (int i = 0; i <= deg; ++i)
            {
                s += std::abs(c[i]) * x;
                x *= std::abs(t);
            }
            return s;
        }

        double refineRoot(const double *f, const double *df, int deg, double a, double b, double fa)
        {
            // Keep f(lo) <= 0 <= f(hi) in orientation.
            bool increasing = fa < 0.0;
            double lo = a, hi = b;
            double x = 0.5 * (lo + hi);
            for (int it = 0; it < kMaxRootIterations; ++it)
            {
                const double fx = evaluate(f, deg, x);
                if (fx == 0.0)
                    return x;
                if ((fx < 0.0) == increasing)
                    lo = x;
                else
                    hi = x;
                if (std::abs(hi - lo) <= 2.0 * kEps * std::max(std::abs(lo), std::abs(hi)) || hi == lo)
                    break;
                const double dfx = evaluate(df, deg - 1, x);
                double next = 0.5 * (lo + hi);
                if (dfx != 0.0)
                {
                    const double step = fx / dfx;
                    // Converged: the step is below x's rounding. (Tested before the bracket: x has
                    // just become one of its ends, so even a step of rounding size leaves it, and
                    // bisecting then costs some 50 halvings when Newton approaches from one side.)
                    if (std::abs(step) <= kStepTolerance * kEps * std::abs(x))
                        return x;
                    next = x - step;
                }
                const double mn = std::min(lo, hi), mx = std::max(lo, hi);
                if (!(next > mn && next < mx))
                    next = 0.5 * (lo + hi);
                if (next == x)
                    break;
                x = next;
            }
            return x;
        }

        /// The roots of c (degree deg >= 1, c[deg] != 0) in [lo, hi], sorted, unique; returns how
        /// many were written to out (room for deg + 1). Heap-free: recursion on the stack.
        int rootsCore(const double *c, int deg, double lo, double hi, double *out)
        {
            int count = 0;
            auto keep = [&](double r)
            {
                if (r >= lo && r <= hi)
                    out[count++] = r;
            };
            if (deg == 1)
            {
                keep(-c[0] / c[1]);
                return count;
            }
            if (deg == 2)
            {
                const double a = c[2], b = c[1], cc = c[0];
                const double disc = b * b - 4.0 * a * cc;
                const double tol = kTouchTolerance * kEps * (b * b + 4.0 * std::abs(a * cc));
                if (disc < -tol)
                    return count;
                if (disc <= tol)
                    keep(-b / (2.0 * a));
                else
                {
                    // Stable form: no cancellation between -b and the root of the discriminant.
                    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
                    const double r1 = q / a;
                    const double r2 = q != 0.0 ? cc / q : -r1;
                    keep(std::min(r1, r2));
                    keep(std::max(r1, r2));
                }
                return count;
            }
            double df[kInlineDegree + 4];
            for (int i = 1; i <= deg; ++i)
                df[i - 1] = static_cast<double>(i) * c[i];
            if (lo >= 0.0)
            {
                // Budan's theorem (Descartes' rule of signs for the polynomial shifted to lo): the
                // sign changes of the coefficients of q(x) = c(x + lo) bound the number of roots
                // beyond lo and share its parity. None: no root in (lo, hi]; one: a single simple
                // root beyond lo, in [lo, hi] exactly when the ends' signs differ, found without
                // isolating the critical points. The shift rounds: a coefficient within its
                // rounding bound of 0 (and lo itself a root, q(0) = 0) leaves it to the general way.
                double q[kInlineDegree + 4] = {}, scale[kInlineDegree + 4] = {};
                for (int i = 0; i <= deg; ++i)
                {
                    q[i] = c[i];
                    scale[i] = std::abs(c[i]);
                }
                if (lo > 0.0)
                    for (int k = 0; k < deg; ++k)
                        for (int i = deg - 1; i >= k; --i)
                        {
                            q[i] += lo * q[i + 1];
                            scale[i] += lo * scale[i + 1];
                        }
                const double tolerance = 4.0 * static_cast<double>(deg + 1) * kEps;
                bool certain = std::abs(q[0]) > tolerance * scale[0];
                int changes = 0;
                double previous = 0.0;
                for (int i = 0; certain && i <= deg; ++i)
                {
                    if (scale[i] == 0.0)
                        continue;  // (exactly 0: every coefficient it sums is)
                    certain = std::abs(q[i]) > tolerance * scale[i];
                    if (previous != 0.0 && (q[i] < 0.0) != (previous < 0.0))
                        ++changes;
                    previous = q[i];
                }
                if (certain && changes == 0)
                    return 0;
                if (certain && changes == 1)
                {
                    const double fa = evaluate(c, deg, lo), fb = evaluate(c, deg, hi);
                    if (fa == 0.0)
                        keep(lo);
                    else if (fb == 0.0)
                        keep(hi);
                    else if ((fa < 0.0) != (fb < 0.0))
                        out[count++] = refineRoot(c, df, deg, lo, hi, fa);
                    return count;
                }
            }
            double points[kInlineDegree + 4];
            int np = 0;
            points[np++] = lo;
            double critical[kInlineDegree + 4];
            const int nc = rootsCore(df, deg - 1, lo, hi, critical);
            for (int i = 0; i < nc; ++i)
                if (critical[i] > lo && critical[i] < hi)
                    points[np++] = critical[i];
            points[np++] = hi;

            for (int i = 0; i + 1 < np; ++i)
            {
                const double a = points[i], b = points[i + 1];
                const double fa = evaluate(c, deg, a), fb = evaluate(c, deg, b);
                const bool first = i == 0;
                if (fa == 0.0 || (!first && std::abs(fa) <= kTouchTolerance * kEps * evaluationScale(c, deg, a)))
                    out[count++] = a;
                else if (fb != 0.0 && (fa < 0.0) != (fb < 0.0))
                    out[count++] = refineRoot(c, df, deg, a, b, fa);
            }
            if (evaluate(c, deg, hi) == 0.0)
                out[count++] = hi;

            std::sort(out, out + count);
            const auto last = std::unique(
                out, out + count,
                [](double x, double y) { return std::abs(x - y) <= 4.0 * kEps * std::max(std::abs(x), std::abs(y)); });
            return static_cast<int>(last - out);
        }
    }  // namespace

    Polynomial::Polynomial(std::vector<double> coefficients) : c_(std::move(coefficients)) {}

    int Polynomial::degree() const
    {
        int d = static_cast<int>(c_.size()) - 1;
        while (d >= 0 && c_[static_cast<std::size_t>(d)] == 0.0)
            --d;
        return d;
    }

    double Polynomial::operator()(double t) const
    {
        double v = 0.0;
        for (auto it = c_.rbegin(); it != c_.rend(); ++it)
            v = v * t + *it;
        return v;
    }

    Polynomial Polynomial::derivative() const
    {
        if (c_.size() <= 1)
            return Polynomial({0.0});
        std::vector<double> d(c_.size() - 1);
        for (std::size_t i = 1; i < c_.size(); ++i)
            d[i - 1] = static_cast<double>(i) * c_[i];
        return Polynomial(std::move(d));
    }

    Polynomial Polynomial::operator*(const Polynomial &other) const
    {
        if (c_.empty() || other.c_.empty())
            return Polynomial({0.0});
        std::vector<double> r(c_.size() + other.c_.size() - 1, 0.0);
        for (std::size_t i = 0; i < c_.size(); ++i)
            for (std::size_t j = 0; j < other.c_.size(); ++j)
                r[i + j] += c_[i] * other.c_[j];
        return Polynomial(std::move(r));
    }

    Polynomial Polynomial::operator+(const Polynomial &other) const
    {
        std::vector<double> r(std::max(c_.size(), other.c_.size()), 0.0);
        for (std::size_t i = 0; i < c_.size(); ++i)
            r[i] += c_[i];
        for (std::size_t i = 0; i < other.c_.size(); ++i)
            r[i] += other.c_[i];
        return Polynomial(std::move(r));
    }

    double Polynomial::integrate(double a, double b) const
    {
        double fa = 0.0, fb = 0.0;
        for (std::size_t i = c_.size(); i-- > 0;)
        {
            const double k = c_[i] / static_cast<double>(i + 1);
            fa = fa * a + k;
            fb = fb * b + k;
        }
        return fb * b - fa * a;
    }

    std::vector<double> Polynomial::realRoots(double lo, double hi) const
    {
        std::vector<double> roots(static_cast<std::size_t>(std::max(0, degree())) + 2);
        roots.resize(realRootsOf(c_.data(), degree(), lo, hi, roots.data()));
        return roots;
    }

    std::size_t realRootsOf(const double *c, int degree, double lo, double hi, double *roots)
    {
        while (degree >= 0 && c[degree] == 0.0)
            --degree;
        if (!(lo <= hi) || degree <= 0)
            return 0;
        if (degree > kInlineDegree)
            throw std::invalid_argument("flatlattice: realRootsOf handles degree <= " + std::to_string(kInlineDegree) +
                                        " (got " + std::to_string(degree) + ")");
        return static_cast<std::size_t>(rootsCore(c, degree, lo, hi, roots));
    }
}  // namespace flatlattice
