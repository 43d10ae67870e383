#include "flatlattice/core/FlightLimits.h"

#include "core/Roots.h"
#include "core/Validate.h"
#include "flatlattice/core/Flatness.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace flatlattice
{
    namespace
    {
        constexpr double kPi = 3.14159265358979323846;
        /// Highest degree built here: R of the body rate at order 4 (N' F has degree 5 + 4).
        constexpr int kMaxDegree = 9;
        static_assert(kMaxDegree <= kInlineDegree, "realRootsOf must handle every polynomial built here");

        /// A polynomial of small degree on the stack: the checks run per primitive on the hot path.
        struct Poly
        {
            std::array<double, kMaxDegree + 1> c{};
            int degree = -1;  // -1: zero

            double operator()(double t) const
            {
                double v = 0.0;
                for (int i = degree; i >= 0; --i)
                    v = v * t + c[static_cast<std::size_t>(i)];
                return v;
            }
        };

        Poly operator*(const Poly &x, const Poly &y)
        {
            Poly r;
            if (x.degree < 0 || y.degree < 0)
                return r;
            r.degree = x.degree + y.degree;
            for (int i = 0; i <= x.degree; ++i)
                for (int k = 0; k <= y.degree; ++k)
                    r.c[static_cast<std::size_t>(i + k)] +=
                        x.c[static_cast<std::size_t>(i)] * y.c[static_cast<std::size_t>(k)];
            return r;
        }

        Poly operator+(const Poly &x, const Poly &y)
        {
            Poly r;
            r.degree = std::max(x.degree, y.degree);
            for (int i = 0; i <= r.degree; ++i)
                r.c[static_cast<std::size_t>(i)] = (i <= x.degree ? x.c[static_cast<std::size_t>(i)] : 0.0) +
                                                   (i <= y.degree ? y.c[static_cast<std::size_t>(i)] : 0.0);
            return r;
        }

        Poly scaled(const Poly &x, double s)
        {
            Poly r = x;
            for (int i = 0; i <= r.degree; ++i)
                r.c[static_cast<std::size_t>(i)] *= s;
            return r;
        }

        Poly derivative(const Poly &x)
        {
            Poly r;
            r.degree = x.degree - 1;
            for (int i = 1; i <= x.degree; ++i)
                r.c[static_cast<std::size_t>(i - 1)] = i * x.c[static_cast<std::size_t>(i)];
            return r;
        }

        /// The m-th derivative of the primitive along one axis: sum_i d[m + i] t^i / i!, d[order] = u.
        Poly axis(const Primitive &p, unsigned int m, int ax)
        {
            Poly r;
            double factorial = 1.0;
            for (unsigned int i = 0; m + i <= p.order(); ++i)
            {
                if (i > 0)
                    factorial *= i;
                const unsigned int k = m + i;
                const double d = k == p.order() ? p.input()[ax] : p.start().d[k][ax];
                r.c[i] = d / factorial;
                r.degree = static_cast<int>(i);
            }
            return r;
        }

        /// n = a + g e3 per axis, and F = |n|^2.
        struct Thrust
        {
            std::array<Poly, 3> n;
            Poly F;
        };

        Thrust thrustOf(const Primitive &p)
        {
            Thrust T;
            for (int ax = 0; ax < 3; ++ax)
                T.n[static_cast<std::size_t>(ax)] = axis(p, 2, ax);
            Poly &nz = T.n[2];
            if (nz.degree < 0)
                nz.degree = 0;
            nz.c[0] += kGravity;
            T.F = T.n[0] * T.n[0] + T.n[1] * T.n[1] + nz * nz;
            return T;
        }

        /// Calls visit(t) at 0, tau and every root in [0, tau] of q (every t when q is zero is not
        /// needed: a zero q means the quantity is constant, and the ends hold it).
        template <class Visit>
        void candidates(const Primitive &p, const Poly &q, Visit visit)
        {
            visit(0.0);
            visit(p.duration());
            std::array<double, kMaxDegree + 2> roots{};
            const std::size_t n = realRootsOf(q.c.data(), q.degree, 0.0, p.duration(), roots.data());
            for (std::size_t i = 0; i < n; ++i)
                visit(roots[i]);
        }

        Vec3 thrustVector(const Primitive &p, double t)
        {
            return p.derivative(2, t) + Vec3(0.0, 0.0, kGravity);
        }

        double tiltAt(const Primitive &p, double t)
        {
            const Vec3 n = thrustVector(p, t);
            if (n.norm() < Flatness::kFreeFallThrust)
                return 0.0;
            return std::atan2(n.head<2>().norm(), n.z());
        }

        double bodyRateAt(const Primitive &p, double t)
        {
            const Vec3 n = thrustVector(p, t);
            const double f = n.norm();
            if (f < Flatness::kFreeFallThrust)
                return 0.0;
            const Vec3 z = n / f;
            const Vec3 j = p.derivative(3, t);
            return (j - z * z.dot(j)).norm() / f;
        }
    }  // namespace

    ThrustRange thrustRange(const Primitive &p)
    {
        const Thrust T = thrustOf(p);
        double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
        candidates(p, derivative(T.F),
                   [&](double t)
                   {
                       const double f = thrustVector(p, t).norm();
                       lo = std::min(lo, f);
                       hi = std::max(hi, f);
                   });
        return {lo, hi};
    }

    double maxTilt(const Primitive &p)
    {
        // Through free fall n changes direction abruptly: the tilt's supremum near there is not a
        // critical point, so it is bounded by pi (conservative, and no feasible flight comes near).
        if (thrustRange(p).min < Flatness::kFreeFallThrust)
            return kPi;
        const Thrust T = thrustOf(p);
        const Poly &nz = T.n[2];
        // d/dt (n_z / sqrt(F)) = (2 n_z' F - n_z F') / (2 F^1.5)
        const Poly Q = scaled(derivative(nz) * T.F, 2.0) + scaled(nz * derivative(T.F), -1.0);
        double best = 0.0;
        candidates(p, Q, [&](double t) { best = std::max(best, tiltAt(p, t)); });
        return best;
    }

    double maxBodyRate(const Primitive &p)
    {
        if (p.order() < 3)
            detail::fail("the primitive's order (body rates need jerk)", ">= 3", p.order());
        // Near free fall the rate is unbounded in general (|j x n| / |n|^2).
        if (thrustRange(p).min < Flatness::kFreeFallThrust)
            return std::numeric_limits<double>::infinity();
        const Thrust T = thrustOf(p);
        std::array<Poly, 3> j;
        for (int ax = 0; ax < 3; ++ax)
            j[static_cast<std::size_t>(ax)] = axis(p, 3, ax);
        const Poly j2 = j[0] * j[0] + j[1] * j[1] + j[2] * j[2];
        const Poly jn = j[0] * T.n[0] + j[1] * T.n[1] + j[2] * T.n[2];
        // omega^2 = N / F^2, N = |j|^2 F - (j . n)^2; its critical points: N' F - 2 N F' = 0
        const Poly N = j2 * T.F + scaled(jn * jn, -1.0);
        const Poly R = derivative(N) * T.F + scaled(N * derivative(T.F), -2.0);
        double best = 0.0;
        candidates(p, R, [&](double t) { best = std::max(best, bodyRateAt(p, t)); });
        return best;
    }

    bool withinThrust(const Primitive &p, double thrustMin, double thrustMax)
    {
        detail::requireNonNegative("thrust_min", thrustMin);
        if (std::isnan(thrustMax) || thrustMax <= 0.0)
            detail::fail("thrust_max", "> 0 (infinity: no upper bound)", thrustMax);
        if (thrustMin > thrustMax)
            detail::fail("thrust_min", "<= thrust_max " + std::to_string(thrustMax), thrustMin);
        const ThrustRange r = thrustRange(p);
        return r.min >= thrustMin * (1.0 - kFlightLimitSlack) && r.max <= thrustMax * (1.0 + kFlightLimitSlack);
    }

    bool withinTilt(const Primitive &p, double tiltMax)
    {
        if (!(tiltMax > 0.0 && tiltMax <= kPi))
            detail::fail("tilt_max", "in (0, pi] radians", tiltMax);
        return maxTilt(p) <= tiltMax * (1.0 + kFlightLimitSlack);
    }

    bool withinBodyRate(const Primitive &p, double bodyRateMax)
    {
        if (std::isnan(bodyRateMax) || bodyRateMax <= 0.0)
            detail::fail("body_rate_max", "> 0 (infinity: no bound)", bodyRateMax);
        return maxBodyRate(p) <= bodyRateMax * (1.0 + kFlightLimitSlack);
    }
    double headingAngle(double yaw, const Vec3 &v)
    {
        const double hx = std::cos(yaw), hy = std::sin(yaw);
        return v.x() == 0.0 && v.y() == 0.0 ? 0.0
                                            : std::atan2(std::abs(hx * v.y() - hy * v.x()), hx * v.x() + hy * v.y());
    }

    namespace
    {
        /// The heading check of [t - r, t + r] (withinHeading), halving it at most `depth` times.
        bool headingHolds(const Primitive &p, double t, double r, unsigned int depth, double halfAngle, double minSpeed,
                          double A, double turn)
        {
            const Vec3 v = p.derivative(1, t);
            const double vx = v.x(), vy = v.y();
            const double speed = std::hypot(vx, vy);
            if (speed + A * r <= minSpeed)
                return true;  // no instant of the interval is constrained
            const double angle = headingAngle(p.yaw(t), v);
            const double limit = halfAngle * (1.0 + kFlightLimitSlack);
            if (speed > minSpeed && angle > limit)
                return false;  // this instant breaks it
            const double slowest = speed - A * r;
            if (slowest > 0.0 && speed > 0.0 && angle + (turn + A / slowest) * r <= limit)
                return true;
            if (depth == 0)
                return false;  // unsettled: refused (certified, not exact)
            const double h = 0.5 * r;
            return headingHolds(p, t - h, h, depth - 1, halfAngle, minSpeed, A, turn) &&
                   headingHolds(p, t + h, h, depth - 1, halfAngle, minSpeed, A, turn);
        }
    }  // namespace

    bool withinHeading(const Primitive &p, double halfAngle, double minSpeed)
    {
        if (!(halfAngle > 0.0 && halfAngle <= kPi))
            detail::fail("fov_half_angle", "in (0, pi] radians", halfAngle);
        if (!(minSpeed > 0.0) || std::isinf(minSpeed))
            detail::fail("fov_min_speed", "finite and > 0 m/s (at 0 no motion from rest could be certified)", minSpeed);
        if (halfAngle >= kPi)
            return true;  // every heading is within a half turn
        // the largest horizontal acceleration: the per-axis maxima (exact), their length
        const Vec3 a = p.order() >= 2 ? p.maxAbs(2) : Vec3::Zero();
        const double A = std::hypot(a.x(), a.y());
        const double r = 0.5 * p.duration();
        return headingHolds(p, r, r, kHeadingDepth, halfAngle, minSpeed, A, std::abs(p.yawRate()));
    }

    FlightExtrema flightExtrema(const Trajectory &t)
    {
        FlightExtrema e;
        e.attitudeContinuous = t.order() >= 3;
        const Vec3 a0 = t.order() >= 3 ? t.start().a() : Vec3::Zero();
        e.minThrust = e.maxThrust = (a0 + Vec3(0, 0, kGravity)).norm();
        e.maxTilt = Flatness::tilt(a0);
        if (!t.empty())
        {
            e.minThrust = std::numeric_limits<double>::infinity();
            e.maxThrust = 0.0;
            e.maxTilt = 0.0;
        }
        for (const Primitive &p : t.primitives())
        {
            const ThrustRange range = thrustRange(p);
            e.minThrust = std::min(e.minThrust, range.min);
            e.maxThrust = std::max(e.maxThrust, range.max);
            e.maxTilt = std::max(e.maxTilt, maxTilt(p));
            if (e.attitudeContinuous)
                e.maxBodyRate = std::max(e.maxBodyRate, maxBodyRate(p));
        }
        return e;
    }
}  // namespace flatlattice
