#include "flatlattice/core/Primitive.h"

#include "TestUtil.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

using flatlattice::FlatState;
using flatlattice::LimitNorm;
using flatlattice::Primitive;
using flatlattice::Vec3;

TEST(Primitive, EndpointsMatchTheClosedForm)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 4; ++order)
        for (int trial = 0; trial < 200; ++trial)
        {
            const FlatState s = rng.state(order, 3);
            const Vec3 u = rng.vector(5.0, 3);
            const double tau = rng.uniform(0.05, 2.0);
            const Primitive p(s, u, tau, order, 3);
            // p(t) = sum_{m<k} d_m t^m / m! + u t^k / k!
            Vec3 expected = Vec3::Zero();
            double f = 1.0;
            for (unsigned int m = 0; m < order; ++m)
            {
                expected += s.d[m] * std::pow(tau, m) / f;
                f *= m + 1;
            }
            expected += u * std::pow(tau, order) / f;
            EXPECT_LT((p.end().p() - expected).norm(), 1e-12 * (1.0 + expected.norm()));
            EXPECT_EQ(p.derivative(order, 0.3), u);
            if (order < 4)
            {
                EXPECT_EQ(p.evaluate(0.1).d[order], u);
            }
            EXPECT_EQ(p.derivative(0, 0.0), s.p());
            // the end state holds exactly the state's derivatives, nothing higher
            for (unsigned int m = order; m < 4; ++m)
                EXPECT_EQ(p.end().d[m], Vec3::Zero());
            // derivative m is the time derivative of derivative m-1 (central differences)
            const double t = 0.5 * tau, h = 1e-5;
            for (unsigned int m = 1; m <= order; ++m)
            {
                const Vec3 fd = (p.derivative(m - 1, t + h) - p.derivative(m - 1, t - h)) / (2 * h);
                EXPECT_LT((fd - p.derivative(m, t)).norm(), 1e-5 * (1.0 + fd.norm()));
            }
        }
}

TEST(Primitive, EffortAndCost)
{
    const Primitive p(FlatState{}, Vec3(1.0, -2.0, 2.0), 0.5, 3, 3);
    EXPECT_DOUBLE_EQ(p.controlEffort(), 9.0 * 0.5);
    EXPECT_DOUBLE_EQ(p.cost(10.0), (9.0 + 10.0) * 0.5);
}

namespace
{
    /// Rigorous bound on |q'| over [0, tau] from the coefficients, for the sampling error.
    double derivativeBound(const flatlattice::Polynomial &q, double tau)
    {
        const flatlattice::Polynomial dq = q.derivative();
        const auto &c = dq.coefficients();
        double b = 0.0;
        for (std::size_t i = 0; i < c.size(); ++i)
            b += std::abs(c[i]) * std::pow(tau, static_cast<double>(i));
        return b;
    }
}  // namespace

// Oracle: dense sampling. The closed form may never fall below a sampled value, and may exceed
// the sampled maximum only by the sampling error bound (Lipschitz constant times half a step).
TEST(Primitive, ExtremaAgreeWithDenseSampling)
{
    flatlattice::test::Random rng;
    constexpr int kPrimitivesPerOrder = 100000;
    constexpr int kSamples = 64;
    for (unsigned int order = 1; order <= 4; ++order)
    {
        int failures = 0;
        for (int trial = 0; trial < kPrimitivesPerOrder && failures < 5; ++trial)
        {
            const unsigned int dim = rng.integer(2, 3);
            const Primitive p(rng.state(order, dim, 3.0), rng.vector(10.0, dim), rng.uniform(0.05, 2.0), order, dim);
            const double tau = p.duration();
            const double dt = tau / kSamples;
            for (unsigned int m = 0; m <= order; ++m)
            {
                const Vec3 closed = p.maxAbs(m);
                const double closedNorm = p.maxNorm(m);
                Vec3 sampled = Vec3::Zero();
                double sampledNorm = 0.0;
                for (int s = 0; s <= kSamples; ++s)
                {
                    const Vec3 v = p.derivative(m, s * dt);
                    sampled = sampled.cwiseMax(v.cwiseAbs());
                    sampledNorm = std::max(sampledNorm, v.norm());
                }
                double normBound = 0.0;
                for (unsigned int axis = 0; axis < dim; ++axis)
                {
                    const auto q = p.axisPolynomial(axis, m);
                    const double L = derivativeBound(q, tau);
                    normBound += L * L;
                    const double tol = 1e-12 * (1.0 + sampled[axis]);
                    if (closed[axis] < sampled[axis] - tol || closed[axis] > sampled[axis] + 0.5 * L * dt + tol)
                    {
                        ++failures;
                        ADD_FAILURE() << "order " << order << " m " << m << " axis " << axis << " closed "
                                      << closed[axis] << " sampled " << sampled[axis] << " trial " << trial;
                    }
                }
                const double tol = 1e-12 * (1.0 + sampledNorm);
                if (closedNorm < sampledNorm - tol || closedNorm > sampledNorm + 0.5 * std::sqrt(normBound) * dt + tol)
                {
                    ++failures;
                    ADD_FAILURE() << "order " << order << " m " << m << " norm closed " << closedNorm << " sampled "
                                  << sampledNorm << " trial " << trial;
                }
                EXPECT_DOUBLE_EQ(p.maxMagnitude(m, LimitNorm::Infinity), closed.maxCoeff());
            }
        }
    }
}

// An interior maximum that an early-exit root search misses: velocity peaks inside the primitive
// at the second root of the acceleration, with the first root outside [0, tau].
TEST(Primitive, ConsidersEveryCriticalPoint)
{
    FlatState s;
    // snap control, 1-D along x: a(t) = a0 + j0 t + u t^2 / 2 with roots at t = 0.5 and t = -3
    // a(t) = 0.5 (t - 0.5)(t + 3) = 0.5 t^2 + 1.25 t - 0.75
    s.v() = Vec3(0.0, 0.0, 0.0);
    s.a() = Vec3(-0.75, 0.0, 0.0);
    s.j() = Vec3(1.25, 0.0, 0.0);
    const Primitive p(s, Vec3(1.0, 0.0, 0.0), 1.0, 4, 3);
    // velocity v(t) = -0.75 t + 0.625 t^2 + t^3 / 6 has its minimum at t = 0.5
    const double v05 = -0.75 * 0.5 + 0.625 * 0.25 + 0.125 / 6.0;
    const double v1 = -0.75 + 0.625 + 1.0 / 6.0;
    EXPECT_NEAR(p.maxAbs(1).x(), std::max(std::abs(v05), std::abs(v1)), 1e-14);
}

TEST(Primitive, RejectsBadArguments)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const FlatState s;
    EXPECT_THROW(Primitive(s, Vec3::Zero(), 0.0, 2, 3), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3::Zero(), -1.0, 2, 3), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3::Zero(), nan, 2, 3), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3::Zero(), inf, 2, 3), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3::Zero(), 1.0, 0, 3), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3::Zero(), 1.0, 5, 3), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3::Zero(), 1.0, 2, 1), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3::Zero(), 1.0, 2, 4), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3(nan, 0, 0), 1.0, 2, 3), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3(0, 0, 1), 1.0, 2, 2), std::invalid_argument);
    FlatState bad;
    bad.v() = Vec3(0.0, inf, 0.0);
    EXPECT_THROW(Primitive(bad, Vec3::Zero(), 1.0, 2, 3), std::invalid_argument);
    // derivatives above the order are ignored, even when not finite
    EXPECT_NO_THROW(Primitive(bad, Vec3::Zero(), 1.0, 1, 3));
    try
    {
        Primitive(s, Vec3::Zero(), -0.25, 2, 3);
        FAIL();
    }
    catch (const std::invalid_argument &e)
    {
        EXPECT_NE(std::string(e.what()).find("tau"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("-0.25"), std::string::npos);
    }
    const Primitive p(s, Vec3::Zero(), 1.0, 2, 3);
    EXPECT_THROW(p.maxAbs(5), std::invalid_argument);
}

TEST(Primitive, RangeAgreesWithDenseSampling)
{
    // min and max per axis of every derivative: never beyond the samples' hull by more than the
    // sampling error, never inside it.
    flatlattice::test::Random rng(31);
    for (unsigned int order = 1; order <= 4; ++order)
        for (int trial = 0; trial < 300; ++trial)
        {
            const unsigned int dim = trial % 3 == 0 ? 2 : 3;
            const Primitive p(rng.state(order, dim), rng.vector(5.0, dim), rng.uniform(0.05, 2.0), order, dim);
            for (unsigned int m = 0; m <= order; ++m)
            {
                Vec3 lo, hi;
                p.range(m, lo, hi);
                Vec3 slo = p.derivative(m, 0.0), shi = slo;
                const int n = 4000;
                for (int i = 0; i <= n; ++i)
                {
                    const Vec3 d = p.derivative(m, p.duration() * i / n);
                    slo = slo.cwiseMin(d);
                    shi = shi.cwiseMax(d);
                }
                const double tol = 1e-9 * (1.0 + shi.cwiseAbs().maxCoeff() + slo.cwiseAbs().maxCoeff());
                // sampling error: a smooth extremum moves at most |d''| (dt/2)^2 / 2; the scale keeps it loose
                const double sampling = 1e-5 * (1.0 + p.maxAbs(m).maxCoeff());
                EXPECT_TRUE(((lo - slo).array() <= tol).all()) << order << " " << m;
                EXPECT_TRUE(((shi - hi).array() <= tol).all()) << order << " " << m;
                EXPECT_TRUE(((slo - lo).array() <= sampling).all()) << order << " " << m;
                EXPECT_TRUE(((hi - shi).array() <= sampling).all()) << order << " " << m;
                if (dim == 2)
                {
                    EXPECT_EQ(lo.z(), 0.0);
                    EXPECT_EQ(hi.z(), 0.0);
                }
            }
        }
    const Primitive p(FlatState{}, Vec3(1, 0, 0), 1.0, 1, 3);
    Vec3 lo, hi;
    EXPECT_THROW(p.range(5, lo, hi), std::invalid_argument);
}

TEST(Primitive, TheYawTurnsAtItsRateAndCostsItsSquare)
{
    FlatState s;
    s.p() = Vec3(1, 2, 3);
    s.v() = Vec3(0.5, 0, 0);
    s.yaw = 0.25;
    const Primitive p(s, Vec3(1, -2, 0.5), 0.4, 2, 3, -1.5);
    EXPECT_EQ(p.yawRate(), -1.5);
    EXPECT_EQ(p.yaw(0.0), 0.25);
    EXPECT_EQ(p.yaw(0.2), 0.25 + -1.5 * 0.2);
    EXPECT_EQ(p.end().yaw, 0.25 + -1.5 * 0.4);
    EXPECT_EQ(p.evaluate(0.1).yaw, p.yaw(0.1));
    EXPECT_EQ(p.stateAt(0.3).yaw, p.yaw(0.3));
    EXPECT_EQ(p.start().yaw, 0.25);
    EXPECT_DOUBLE_EQ(p.yawEffort(), 1.5 * 1.5 * 0.4);
    EXPECT_DOUBLE_EQ(p.controlEffort(), (1.0 + 4.0 + 0.25) * 0.4);
    EXPECT_DOUBLE_EQ(p.cost(3.0), (1.0 + 4.0 + 0.25 + 1.5 * 1.5 + 3.0) * 0.4);
    // the position's polynomials do not depend on the yaw
    const Primitive held(FlatState{s.d, 0.0}, Vec3(1, -2, 0.5), 0.4, 2, 3);
    EXPECT_EQ(held.yawRate(), 0.0);
    for (const double t : {0.0, 0.13, 0.4})
        for (unsigned int m = 0; m <= 2; ++m)
            EXPECT_EQ(held.derivative(m, t), p.derivative(m, t));
    EXPECT_THROW(Primitive(s, Vec3::Zero(), 0.4, 2, 3, std::nan("")), std::invalid_argument);
    EXPECT_THROW(Primitive(s, Vec3::Zero(), 0.4, 2, 3, std::numeric_limits<double>::infinity()), std::invalid_argument);
    FlatState bad = s;
    bad.yaw = std::nan("");
    EXPECT_THROW(Primitive(bad, Vec3::Zero(), 0.4, 2, 3), std::invalid_argument);
}
