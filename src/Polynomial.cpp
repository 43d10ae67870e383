#include "flatlattice/Polynomial.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

        /// Bound on the rounding error of evaluating the polynomial at t.
        double evaluationScale(const std::vector<double> &c, double t)
        {
            double s = 0.0, x = 1.0;
            for (double ci : c)
            {
                s += std::abs(ci) * x;
                x *= std::abs(t);
            }
            return s;
        }

        double refineRoot(const Polynomial &f, const Polynomial &df, double a, double b, double fa)
        {
            // Keep f(lo) <= 0 <= f(hi) in orientation.
            bool increasing = fa < 0.0;
            double lo = a, hi = b;
            double x = 0.5 * (lo + hi);
            for (int it = 0; it < kMaxRootIterations; ++it)
            {
                const double fx = f(x);
                if (fx == 0.0)
                    return x;
                if ((fx < 0.0) == increasing)
                    lo = x;
                else
                    hi = x;
                if (std::abs(hi - lo) <= 2.0 * kEps * std::max(std::abs(lo), std::abs(hi)) || hi == lo)
                    break;
                const double dfx = df(x);
                double next = dfx != 0.0 ? x - fx / dfx : 0.5 * (lo + hi);
                const double mn = std::min(lo, hi), mx = std::max(lo, hi);
                if (!(next > mn && next < mx))
                    next = 0.5 * (lo + hi);
                if (next == x)
                    break;
                x = next;
            }
            return x;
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
        std::vector<double> roots;
        if (!(lo <= hi))
            return roots;
        const int d = degree();
        if (d <= 0)
            return roots;
        auto keep = [&](double r)
        {
            if (r >= lo && r <= hi)
                roots.push_back(r);
        };
        if (d == 1)
        {
            keep(-c_[0] / c_[1]);
            return roots;
        }
        if (d == 2)
        {
            const double a = c_[2], b = c_[1], c = c_[0];
            const double disc = b * b - 4.0 * a * c;
            const double tol = kTouchTolerance * kEps * (b * b + 4.0 * std::abs(a * c));
            if (disc < -tol)
                return roots;
            if (disc <= tol)
                keep(-b / (2.0 * a));
            else
            {
                // Stable form: no cancellation between -b and the root of the discriminant.
                const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
                const double r1 = q / a;
                const double r2 = q != 0.0 ? c / q : -r1;
                keep(std::min(r1, r2));
                keep(std::max(r1, r2));
            }
            return roots;
        }

        const Polynomial df = derivative();
        std::vector<double> points{lo};
        for (double cp : df.realRoots(lo, hi))
            if (cp > lo && cp < hi)
                points.push_back(cp);
        points.push_back(hi);

        for (std::size_t i = 0; i + 1 < points.size(); ++i)
        {
            const double a = points[i], b = points[i + 1];
            const double fa = (*this)(a), fb = (*this)(b);
            const bool first = i == 0;
            if (fa == 0.0 || (!first && std::abs(fa) <= kTouchTolerance * kEps * evaluationScale(c_, a)))
                roots.push_back(a);
            else if (fb != 0.0 && (fa < 0.0) != (fb < 0.0))
                roots.push_back(refineRoot(*this, df, a, b, fa));
        }
        if ((*this)(hi) == 0.0)
            roots.push_back(hi);

        std::sort(roots.begin(), roots.end());
        roots.erase(std::unique(roots.begin(), roots.end(),
                                [](double x, double y)
                                { return std::abs(x - y) <= 4.0 * kEps * std::max(std::abs(x), std::abs(y)); }),
                    roots.end());
        return roots;
    }
}  // namespace flatlattice
