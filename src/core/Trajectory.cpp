#include "flatlattice/core/Trajectory.h"

#include "core/Validate.h"

#include <algorithm>
#include <cmath>
#include <istream>
#include <iterator>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace flatlattice
{
    bool Trajectory::sameJunction(const FlatState &a, const FlatState &b, unsigned int order)
    {
        for (unsigned int m = 0; m < order; ++m)
            for (int i = 0; i < 3; ++i)
            {
                const double x = a.d[m][i], y = b.d[m][i];
                if (std::abs(x - y) > kContinuityTolerance * (1.0 + std::max(std::abs(x), std::abs(y))))
                    return false;
            }
        return std::abs(a.yaw - b.yaw) <= kContinuityTolerance * (1.0 + std::max(std::abs(a.yaw), std::abs(b.yaw)));
    }

    Trajectory::Trajectory(unsigned int dim, unsigned int order, const FlatState &start)
      : dim_(detail::requireRange("dim", dim, 2, 3)), order_(detail::requireRange("order", order, 1, kMaxOrder))
    {
        for (unsigned int m = 0; m < order; ++m)
        {
            detail::requireFiniteVector("start derivative " + std::to_string(m), start.d[m]);
            start_.d[m] = start.d[m];
            if (dim == 2)
                start_.d[m].z() = 0.0;
        }
        start_.yaw = detail::requireFinite("start yaw", start.yaw);
        startTimes_.push_back(0.0);
    }

    FlatState Trajectory::end() const
    {
        return primitives_.empty() ? start_ : primitives_.back().end();
    }

    void Trajectory::append(const Vec3 &u, double tau, double yawRate)
    {
        primitives_.emplace_back(end(), u, tau, order_, dim_, yawRate);
        startTimes_.push_back(startTimes_.back() + tau);
    }

    void Trajectory::append(const Primitive &primitive)
    {
        if (primitive.order() != order_ || primitive.dim() != dim_)
            throw std::invalid_argument("flatlattice: cannot append a primitive of order " +
                                        std::to_string(primitive.order()) + " and dim " +
                                        std::to_string(primitive.dim()) + " to a trajectory of order " +
                                        std::to_string(order_) + " and dim " + std::to_string(dim_));
        if (!sameJunction(primitive.start(), end(), order_))
            throw std::invalid_argument("flatlattice: primitive " + std::to_string(primitives_.size()) +
                                        " does not start where the trajectory ends (not C^" +
                                        std::to_string(order_ - 1) + ")");
        primitives_.push_back(primitive);
        startTimes_.push_back(startTimes_.back() + primitive.duration());
    }

    double Trajectory::duration() const
    {
        return startTimes_.back();
    }

    std::size_t Trajectory::pieceAt(double &t) const
    {
        if (std::isnan(t))
            detail::fail("t", "a number", t);
        t = std::min(std::max(t, 0.0), duration());
        // the last primitive whose start time is <= t
        auto it = std::upper_bound(startTimes_.begin(), startTimes_.end() - 1, t);
        std::size_t i = static_cast<std::size_t>(std::distance(startTimes_.begin(), it)) - 1;
        i = std::min(i, primitives_.size() - 1);
        t = std::min(t - startTimes_[i], primitives_[i].duration());
        return i;
    }

    FlatState Trajectory::evaluate(double t) const
    {
        if (primitives_.empty())
            return start_;
        const std::size_t i = pieceAt(t);
        return primitives_[i].evaluate(t);
    }

    double Trajectory::yawRateAt(double t) const
    {
        if (primitives_.empty())
            return 0.0;
        return primitives_[pieceAt(t)].yawRate();
    }

    double Trajectory::maxYawRate() const
    {
        double best = 0.0;
        for (const Primitive &p : primitives_)
            best = std::max(best, std::abs(p.yawRate()));
        return best;
    }

    double Trajectory::yawEffort() const
    {
        double J = 0.0;
        for (const Primitive &p : primitives_)
            J += p.yawEffort();
        return J;
    }

    double Trajectory::integralSquaredDerivative(unsigned int m) const
    {
        detail::requireRange("derivative order m", m, 1, kMaxOrder);
        double J = 0.0;
        for (const Primitive &p : primitives_)
            for (unsigned int axis = 0; axis < dim_; ++axis)
            {
                const Polynomial q = p.axisPolynomial(axis, m);
                J += (q * q).integrate(0.0, p.duration());
            }
        return J;
    }

    double Trajectory::controlEffort() const
    {
        double J = 0.0;
        for (const Primitive &p : primitives_)
            J += p.controlEffort();
        return J;
    }

    double Trajectory::cost(double rho) const
    {
        double c = 0.0;
        for (const Primitive &p : primitives_)
            c += p.cost(rho);
        return c;
    }

    double Trajectory::maxMagnitude(unsigned int m, LimitNorm norm) const
    {
        double best = 0.0;
        for (const Primitive &p : primitives_)
            best = std::max(best, p.maxMagnitude(m, norm));
        return best;
    }

    std::vector<TrajectorySample> Trajectory::sample(double dt) const
    {
        detail::requirePositive("dt", dt);
        const double T = duration();
        std::vector<TrajectorySample> out;
        const auto steps = static_cast<std::size_t>(std::floor(T / dt));
        out.reserve(steps + 2);
        for (std::size_t i = 0; i <= steps; ++i)
        {
            const double t = static_cast<double>(i) * dt;
            if (t < T || i == 0)
                out.push_back({t, evaluate(t), yawRateAt(t)});
        }
        if (T > 0.0)
            out.push_back({T, evaluate(T), yawRateAt(T)});
        return out;
    }
}  // namespace flatlattice
