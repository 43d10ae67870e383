#include "flatlattice/core/Primitive.h"

#include "core/Roots.h"
#include "core/Validate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

namespace flatlattice
{
    namespace
    {
        constexpr std::array<double, kMaxOrder + 1> kFactorial{1.0, 1.0, 2.0, 6.0, 24.0};

        /// kFalling[i][m] = i! / (i - m)! for m <= i <= 4.
        constexpr double kFalling[kMaxOrder + 1][kMaxOrder + 1] = {
            {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 2, 0, 0}, {1, 3, 6, 6, 0}, {1, 4, 12, 24, 24}};
    }  // namespace

    Primitive::Primitive(const FlatState &start, const Vec3 &u, double tau, unsigned int order, unsigned int dim,
                         double yawRate)
      : u_(u), tau_(tau), yawRate_(yawRate), order_(order), dim_(dim)
    {
        detail::requireRange("order", order, 1, kMaxOrder);
        detail::requireRange("dim", dim, 2, 3);
        detail::requirePositive("tau", tau);
        detail::requireFiniteVector("u", u);
        if (!std::isfinite(yawRate + start.yaw))  // (one test: a NaN or an infinity makes the sum NaN or infinite)
        {
            detail::requireFinite("yaw rate", yawRate);
            detail::requireFinite("start yaw", start.yaw);
        }
        start_.yaw = start.yaw;
        for (unsigned int m = 0; m < order; ++m)
        {
            if (!start.d[m].allFinite())  // the name is built only when it is needed
                detail::requireFiniteVector("start derivative " + std::to_string(m), start.d[m]);
            start_.d[m] = start.d[m];
        }
        if (dim == 2)
        {
            if (u.z() != 0.0)
                detail::fail("u[2] of a planar primitive", "0", u.z());
            for (unsigned int m = 0; m < order; ++m)
                if (start.d[m].z() != 0.0)
                    detail::fail("start derivative " + std::to_string(m) + "[2] of a planar primitive", "0",
                                 start.d[m].z());
        }
        // (a planar primitive's z coefficients stay 0); unrolled per order
        auto fill = [&](auto k)
        {
            constexpr unsigned int kOrder = decltype(k)::value;
            for (unsigned int axis = 0; axis < dim; ++axis)
            {
                auto &c0 = c_[0][axis];
                for (unsigned int i = 0; i < kOrder; ++i)
                    c0[i] = start_.d[i][axis] / kFactorial[i];
                c0[kOrder] = u[axis] / kFactorial[kOrder];
                for (unsigned int m = 1; m <= kOrder; ++m)
                    for (unsigned int i = 0; i + m <= kOrder; ++i)
                        c_[m][axis][i] = c0[i + m] * kFalling[i + m][m];
            }
        };
        switch (order)
        {
            case 1:
                fill(std::integral_constant<unsigned int, 1>());
                break;
            case 2:
                fill(std::integral_constant<unsigned int, 2>());
                break;
            case 3:
                fill(std::integral_constant<unsigned int, 3>());
                break;
            default:
                fill(std::integral_constant<unsigned int, 4>());
                break;
        }
    }

    void Primitive::badDerivativeOrder(unsigned int m)
    {
        detail::requireRange("derivative order m", m, 0, kMaxOrder);  // throws: m > kMaxOrder
        throw std::logic_error("flatlattice: badDerivativeOrder called with a valid order");
    }

    FlatState Primitive::evaluate(double t) const
    {
        FlatState s;
        for (unsigned int m = 0; m < kMaxOrder; ++m)
            s.d[m] = derivative(m, t);
        s.yaw = yaw(t);
        return s;
    }

    FlatState Primitive::stateAt(double t) const
    {
        FlatState s;
        for (unsigned int m = 0; m < order_; ++m)
            s.d[m] = derivative(m, t);
        s.yaw = yaw(t);
        return s;
    }

    FlatState Primitive::end() const
    {
        FlatState s;
        for (unsigned int m = 0; m < order_; ++m)
            s.d[m] = derivative(m, tau_);
        s.yaw = yaw(tau_);
        return s;
    }

    Polynomial Primitive::axisPolynomial(unsigned int axis, unsigned int m) const
    {
        detail::requireRange("axis", axis, 0, 2);
        detail::requireRange("derivative order m", m, 0, kMaxOrder);
        if (m > order_)
            return Polynomial({0.0});
        std::vector<double> c(order_ - m + 1);
        for (unsigned int i = 0; i < c.size(); ++i)
            c[i] = coefficient(axis, m, i);
        return Polynomial(std::move(c));
    }

    std::pair<double, double> Primitive::axisRange(unsigned int axis, unsigned int m) const
    {
        if (m > order_)
            return {0.0, 0.0};
        // q(t) = sum_i q_i t^i of degree order - m <= 4; its extrema on [0, tau] are at the end
        // points or at roots of q'(t), of degree <= 3.
        const unsigned int deg = order_ - m;
        std::array<double, kMaxOrder + 1> q{};
        for (unsigned int i = 0; i <= deg; ++i)
            q[i] = coefficient(axis, m, i);
        auto value = [&](double t)
        {
            double v = 0.0;
            for (unsigned int i = deg + 1; i-- > 0;)
                v = v * t + q[i];
            return v;
        };
        const double v0 = value(0.0), v1 = value(tau_);
        std::pair<double, double> range{std::min(v0, v1), std::max(v0, v1)};
        auto include = [&](double t)
        {
            const double v = value(t);
            range.first = std::min(range.first, v);
            range.second = std::max(range.second, v);
        };
        if (deg >= 2)
        {
            // q' has coefficients (i+1) q_{i+1}; degree deg-1 <= 3.
            std::array<double, kMaxOrder> dq{};
            for (unsigned int i = 0; i < deg; ++i)
                dq[i] = static_cast<double>(i + 1) * q[i + 1];
            if (deg == 2)
            {
                if (dq[1] != 0.0)
                {
                    const double t = -dq[0] / dq[1];
                    if (t > 0.0 && t < tau_)
                        include(t);
                }
            }
            else
            {
                std::array<double, kMaxOrder + 2> roots;  // room for degree + 2 (no allocation: searches make many)
                const std::size_t n = realRootsOf(dq.data(), static_cast<int>(deg) - 1, 0.0, tau_, roots.data());
                for (std::size_t i = 0; i < n; ++i)
                    include(roots[i]);
            }
        }
        return range;
    }

    double Primitive::axisMaxAbs(unsigned int axis, unsigned int m) const
    {
        const auto [lo, hi] = axisRange(axis, m);
        return std::max(std::abs(lo), std::abs(hi));
    }

    void Primitive::range(unsigned int m, Vec3 &lo, Vec3 &hi) const
    {
        detail::requireRange("derivative order m", m, 0, kMaxOrder);
        lo.setZero();
        hi.setZero();
        for (unsigned int axis = 0; axis < dim_; ++axis)
            std::tie(lo[axis], hi[axis]) = axisRange(axis, m);
    }

    Vec3 Primitive::maxAbs(unsigned int m) const
    {
        detail::requireRange("derivative order m", m, 0, kMaxOrder);
        Vec3 r = Vec3::Zero();
        for (unsigned int axis = 0; axis < dim_; ++axis)
            r[axis] = axisMaxAbs(axis, m);
        return r;
    }

    double Primitive::maxNorm(unsigned int m) const
    {
        detail::requireRange("derivative order m", m, 0, kMaxOrder);
        if (m > order_)
            return 0.0;
        if (m == order_)
            return u_.norm();
        if (m + 1 == order_)  // linear in t: |q(t)|^2 is a convex quadratic, largest at an end
            return std::max(derivative(m, 0.0).norm(), derivative(m, tau_).norm());
        // q on [0, tau] lies in the convex hull of its Bernstein coefficients (b_0 = q(0) and b_deg =
        // q(tau)): when none of them is longer than the longer end, neither is any q(t)
        const unsigned int deg = order_ - m;
        if (deg == 2)  // (the speed at jerk, the acceleration at snap: most calls)
        {
            double ends0 = 0.0, endsT = 0.0, middle = 0.0;
            for (unsigned int axis = 0; axis < dim_; ++axis)
            {
                const auto &c = c_[m][axis];
                const double q0 = c[0], qT = c[0] + (c[1] + c[2] * tau_) * tau_, b1 = c[0] + 0.5 * c[1] * tau_;
                ends0 += q0 * q0;
                endsT += qT * qT;
                middle += b1 * b1;
            }
            const double ends = std::max(ends0, endsT);
            if (middle <= ends)
                return std::sqrt(ends);
        }
        // |q(t)|^2 = sum over axes of q_axis(t)^2, degree <= 2 (order - m) <= 8.
        std::array<double, 2 * kMaxOrder + 1> sq{};
        for (unsigned int axis = 0; axis < dim_; ++axis)
            for (unsigned int i = 0; i <= deg; ++i)
                for (unsigned int j = 0; j <= deg; ++j)
                    sq[i + j] += coefficient(axis, m, i) * coefficient(axis, m, j);
        const int sqDeg = static_cast<int>(2 * deg);
        std::array<double, 2 * kMaxOrder> dsq{};
        for (int i = 1; i <= sqDeg; ++i)
            dsq[static_cast<std::size_t>(i - 1)] = i * sq[static_cast<std::size_t>(i)];
        auto value = [&](double t)
        {
            double v = 0.0;
            for (int i = sqDeg; i >= 0; --i)
                v = v * t + sq[static_cast<std::size_t>(i)];
            return v;
        };
        double best = std::max(value(0.0), value(tau_));
        std::array<double, 2 * kMaxOrder + 2> roots;
        const std::size_t n = realRootsOf(dsq.data(), sqDeg - 1, 0.0, tau_, roots.data());
        for (std::size_t i = 0; i < n; ++i)
            best = std::max(best, value(roots[i]));
        return std::sqrt(std::max(best, 0.0));
    }

    double Primitive::maxMagnitude(unsigned int m, LimitNorm norm) const
    {
        return norm == LimitNorm::Infinity ? maxAbs(m).maxCoeff() : maxNorm(m);
    }
}  // namespace flatlattice
