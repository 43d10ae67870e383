#include "flatlattice/collision/Body.h"
#include "flatlattice/core/Flatness.h"
#include "flatlattice/core/Primitive.h"

#include "TestUtil.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

using flatlattice::BodyPose;
using flatlattice::EllipsoidBody;
using flatlattice::SphereBody;
using flatlattice::Vec3;

namespace
{
    constexpr double kPi = 3.14159265358979323846;

    /// Distance to the ellipse by dense sampling of its boundary, then golden-section refinement
    /// of the best sample's neighbourhood (a numeric oracle independent of the bisection).
    double ellipseDistanceOracle(double e0, double e1, double x, double y)
    {
        if ((x / e0) * (x / e0) + (y / e1) * (y / e1) <= 1.0)
            return 0.0;
        const int n = 4000;
        auto dist = [&](double t) { return std::hypot(e0 * std::cos(t) - x, e1 * std::sin(t) - y); };
        int best = 0;
        for (int i = 1; i < n; ++i)
            if (dist(2 * kPi * i / n) < dist(2 * kPi * best / n))
                best = i;
        double a = 2 * kPi * (best - 1) / n, b = 2 * kPi * (best + 1) / n;
        const double g = (std::sqrt(5.0) - 1) / 2;
        for (int it = 0; it < 200; ++it)
        {
            const double c = b - g * (b - a), d = a + g * (b - a);
            if (dist(c) < dist(d))
                b = d;
            else
                a = c;
        }
        return dist(0.5 * (a + b));
    }

    Vec3 randomUnit(flatlattice::test::Random &rng)
    {
        Vec3 v;
        do
            v = rng.vector(1.0, 3);
        while (v.norm() < 1e-3 || v.norm() > 1.0);
        return v.normalized();
    }
}  // namespace

TEST(Body, EllipseDistanceMatchesNumericOracle)
{
    flatlattice::test::Random rng;
    for (int i = 0; i < 2000; ++i)
    {
        const double e0 = rng.uniform(0.05, 1.0), e1 = rng.uniform(0.05, 1.0);
        double x = std::abs(rng.uniform(-2, 2)), y = std::abs(rng.uniform(-2, 2));
        if (i % 10 == 0)
            y = 0.0;  // on the axes: the special branches
        if (i % 10 == 1)
            x = 0.0;
        const double d = flatlattice::distanceToEllipse(e0, e1, x, y);
        EXPECT_NEAR(d, ellipseDistanceOracle(e0, e1, x, y), 1e-9) << e0 << " " << e1 << " " << x << " " << y;
    }
}

TEST(Body, EllipseDistanceIsExactToRoundingAcrossScalesAndAspectRatios)
{
    // Semi-axes 1e-4..1e4 (circles included), points from the surface to 1e8 semi-axes out and
    // within 1e-260 rad of an axis: the distance from Eberly's root found in long double by
    // bisection to adjacent values, against distanceToEllipse's, to 1e-13 of the point's size
    // (a root stopped early, e.g. Newton's method on F itself, misses by up to 2 %).
    flatlattice::test::Random rng;
    int compared = 0;
    for (int i = 0; i < 200000; ++i)
    {
        double e0 = std::exp(rng.uniform(std::log(1e-4), std::log(1e4)));
        double e1 = i % 7 == 0 ? e0 : std::exp(rng.uniform(std::log(1e-4), std::log(1e4)));
        const double scale = i % 3 == 0   ? 1.0 + 1e-9 * rng.uniform(0.0, 1.0)
                             : i % 3 == 1 ? rng.uniform(1.0, 2.0)
                                          : std::exp(rng.uniform(0.0, std::log(1e8)));
        double angle = rng.uniform(0.0, kPi / 2);
        if (i % 5 == 0)
            angle = std::exp(-rng.uniform(0.0, 600.0));
        if (i % 5 == 1)
            angle = kPi / 2 - std::exp(-rng.uniform(0.0, 30.0));
        const double x = e0 * std::cos(angle) * scale, y = e1 * std::sin(angle) * scale;
        if (!(x > 0.0 && y > 0.0) || (x / e0) * (x / e0) + (y / e1) * (y / e1) <= 1.0)
            continue;
        // the oracle, in the larger semi-axis' frame as Eberly's equation is written
        long double a0 = static_cast<long double>(e0), a1 = static_cast<long double>(e1);
        long double y0 = static_cast<long double>(x), y1 = static_cast<long double>(y);
        if (a0 < a1)
        {
            std::swap(a0, a1);
            std::swap(y0, y1);
        }
        const long double r0 = (a0 / a1) * (a0 / a1), z0 = y0 / a0, z1 = y1 / a1, n0 = r0 * z0;
        long double lo = z1 - 1, hi = std::sqrt(n0 * n0 + z1 * z1) - 1, s = lo;
        for (int k = 0; k < 20000; ++k)
        {
            s = (lo + hi) / 2;
            if (s == lo || s == hi)
                break;
            const long double u = n0 / (s + r0), w = z1 / (s + 1);
            (u * u + w * w > 1 ? lo : hi) = s;
        }
        const long double px = r0 * y0 / (s + r0), py = y1 / (s + 1);
        const long double exact = std::sqrt((px - y0) * (px - y0) + (py - y1) * (py - y1));
        const double d = flatlattice::distanceToEllipse(e0, e1, x, y);
        ASSERT_LE(std::abs(static_cast<long double>(d) - exact), static_cast<long double>(1e-13 * std::max(x, y)))
            << e0 << " " << e1 << " " << x << " " << y;
        ++compared;
    }
    EXPECT_GT(compared, 150000);
}

TEST(Body, ContainsAndDistanceAgreeWithTheDefinition)
{
    // E = { p + R diag(r, r, h) x : |x| <= 1 } with R from the flatness map, any yaw.
    flatlattice::test::Random rng;
    for (int i = 0; i < 3000; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.6));
        const Vec3 a = rng.vector(12.0, 3);
        const double yaw = rng.uniform(-kPi, kPi);
        const Eigen::Matrix3d R = flatlattice::Flatness::rotation(a, yaw);
        const BodyPose pose = EllipsoidBody::pose(rng.vector(3.0, 3), a);
        ASSERT_NEAR((R.col(2) - pose.zAxis).norm(), 0.0, 1e-12);
        const Vec3 q = pose.position + rng.vector(1.0, 3);
        const Vec3 local = R.transpose() * (q - pose.position);
        const Vec3 scaled(local.x() / body.radius(), local.y() / body.radius(), local.z() / body.halfHeight());
        const double level = scaled.squaredNorm();
        if (std::abs(level - 1.0) > 1e-9)
        {
            EXPECT_EQ(body.contains(pose, q), level < 1.0);
        }
        // Distance: the body-frame point reduces to (radial, axial) in the plane of the axis.
        const double d = body.distance(pose, q);
        const double oracle =
            ellipseDistanceOracle(body.radius(), body.halfHeight(), local.head<2>().norm(), std::abs(local.z()));
        EXPECT_NEAR(d, oracle, 1e-9);
        // near() is distance <= margin
        const double margin = rng.uniform(0.0, 0.3);
        if (std::abs(oracle - margin) > 1e-9)
        {
            EXPECT_EQ(body.near(pose, q, margin), oracle <= margin);
        }
    }
}

TEST(Body, DistanceIsAttainedBySurfacePoints)
{
    // A 3-D brute-force check that the reduction to 2-D is right: no surface point is closer than
    // distance(), and some sampled surface point is within the sampling spacing of it.
    flatlattice::test::Random rng;
    for (int i = 0; i < 50; ++i)
    {
        const EllipsoidBody body(rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.5));
        const Vec3 a = rng.vector(10.0, 3);
        const Eigen::Matrix3d R = flatlattice::Flatness::rotation(a, 0.3);
        const BodyPose pose = EllipsoidBody::pose(Vec3::Zero(), a);
        const Vec3 q = randomUnit(rng) * rng.uniform(0.6, 2.0);
        const double d = body.distance(pose, q);
        double best = 1e9;
        const int n = 300;
        for (int u = 0; u <= n; ++u)
            for (int v = 0; v < 2 * n; ++v)
            {
                const double th = kPi * u / n, ph = kPi * v / n;
                const Vec3 x(body.radius() * std::sin(th) * std::cos(ph), body.radius() * std::sin(th) * std::sin(ph),
                             body.halfHeight() * std::cos(th));
                best = std::min(best, (R * x - q).norm());
            }
        EXPECT_LE(d, best + 1e-12);
        EXPECT_GE(d, best - 2 * kPi * body.reach() / n);
    }
}

TEST(Body, SphereIgnoresAttitudeAndPoseFollowsThrust)
{
    const SphereBody sphere(0.35);
    EXPECT_TRUE(sphere.isSphere());
    EXPECT_DOUBLE_EQ(sphere.reach(), 0.35);
    const BodyPose tilted = EllipsoidBody::pose(Vec3::Zero(), Vec3(9.81, 0, 0));
    EXPECT_NEAR(tilted.zAxis.x(), std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(sphere.distance(tilted, Vec3(1, 0, 0)), 0.65, 1e-12);
    const BodyPose hover = EllipsoidBody::pose(Vec3::Zero(), Vec3(9.81, 0, 0), false);
    EXPECT_EQ(hover.zAxis, Vec3::UnitZ());
    // a flat ellipsoid rolled 90 degrees is thin sideways
    const EllipsoidBody disc(0.35, 0.1);
    BodyPose side;
    side.zAxis = Vec3::UnitY();
    EXPECT_TRUE(disc.contains(side, Vec3(0, 0.09, 0)));
    EXPECT_FALSE(disc.contains(side, Vec3(0, 0.11, 0)));
    EXPECT_TRUE(disc.contains(side, Vec3(0, 0, 0.34)));
}

TEST(Body, RejectsBadSemiAxes)
{
    EXPECT_THROW(EllipsoidBody(0.0, 0.1), std::invalid_argument);
    EXPECT_THROW(EllipsoidBody(0.3, -0.1), std::invalid_argument);
    EXPECT_THROW(EllipsoidBody(std::nan(""), 0.1), std::invalid_argument);
    EXPECT_THROW(SphereBody{std::numeric_limits<double>::infinity()}, std::invalid_argument);
    try
    {
        EllipsoidBody(0.3, 0.0);
        FAIL();
    }
    catch (const std::invalid_argument &e)
    {
        EXPECT_NE(std::string(e.what()).find("half height"), std::string::npos) << e.what();
    }
}

namespace
{
    using flatlattice::BodyPart;
    using flatlattice::CompoundBody;

    /// A quadrotor frame: rotor discs at the ends of four arms of 0.25 m (X configuration) around a
    /// central sphere.
    CompoundBody quadrotor()
    {
        const double arm = 0.25 / std::sqrt(2.0);
        std::vector<BodyPart> parts{{SphereBody(0.1), Vec3::Zero()}};
        for (const double sx : {-1.0, 1.0})
            for (const double sy : {-1.0, 1.0})
                parts.push_back({EllipsoidBody(0.12, 0.04), Vec3(sx * arm, sy * arm, 0.02)});
        return CompoundBody(parts);
    }

    /// The angle of the rotation R0^T R1 (rad).
    double turnAngle(const Eigen::Matrix3d &R0, const Eigen::Matrix3d &R1)
    {
        const double c = 0.5 * ((R0.transpose() * R1).trace() - 1.0);
        return std::acos(std::max(-1.0, std::min(1.0, c)));
    }

    /// Along random primitives of orders lo..hi (each with a random start yaw and a yaw rate in
    /// [-maxYawRate, maxYawRate] when maxYawRate > 0, else the yaw held at 0): the frame's rate of
    /// turn by finite differences of R against sqrt(w^2 + (w + |r|)^2 / cos^2 tilt), and every
    /// part's centre's speed against pointSpeedBound. The largest share of its bound the rate
    /// reaches, and the instants compared.
    std::pair<double, int> compareRateOfTurn(const CompoundBody &body, flatlattice::test::Random &rng, unsigned int lo,
                                             unsigned int hi, int trials, double maxYawRate)
    {
        double worst = 0.0;
        int checked = 0;
        for (unsigned int order = lo; order <= hi; ++order)
            for (int i = 0; i < trials; ++i)
            {
                flatlattice::Primitive p = flatlattice::test::randomPrimitive(rng, order);
                double yawRate = 0.0;
                if (maxYawRate > 0.0)
                {
                    flatlattice::FlatState start = p.start();
                    start.yaw = rng.uniform(-4.0, 4.0);
                    yawRate = rng.uniform(-maxYawRate, maxYawRate);
                    p = flatlattice::Primitive(start, p.input(), p.duration(), order, 3, yawRate);
                }
                const double T = p.duration();
                // the exact rate and tilt bounds along the primitive, from dense samples
                double w = 0.0, tilt = 0.0, speed = 0.0;
                const double dt = 1e-5;
                for (double t = 0.0; t + dt <= T; t += 0.002)
                {
                    const Vec3 a = p.derivative(2, t), j = p.derivative(3, t);
                    const Vec3 n = a + Vec3(0, 0, flatlattice::kGravity);
                    w = std::max(w, (j - n.normalized() * n.normalized().dot(j)).norm() / n.norm());
                    tilt = std::max(tilt, flatlattice::Flatness::tilt(a));
                    speed = std::max(speed, p.derivative(1, t).norm());
                }
                if (tilt > 1.4)  // near 90 degrees the bound grows without limit (and is then not used)
                    continue;
                const double c = std::cos(tilt + 0.01);
                const double W = w * 1.01, r = std::abs(yawRate) * 1.01;
                const double turn = std::sqrt(W * W + (W + r) * (W + r) / (c * c));
                const double bound = body.pointSpeedBound(speed * 1.01, W, tilt + 0.01, yawRate * 1.01);
                for (double t = 0.0; t + dt <= T; t += 0.002)
                {
                    const Eigen::Matrix3d R0 = CompoundBody::rotation(p.derivative(2, t), true, p.yaw(t));
                    const Eigen::Matrix3d R1 = CompoundBody::rotation(p.derivative(2, t + dt), true, p.yaw(t + dt));
                    const double rate = turnAngle(R0, R1) / dt;
                    EXPECT_LE(rate, turn + 1e-6) << "order " << order << " t " << t;
                    worst = std::max(worst, rate / std::max(turn, 1e-12));
                    for (std::size_t k = 0; k < body.parts().size(); ++k)
                    {
                        const Vec3 c0 = body.partPose(k, p.derivative(0, t), R0).position;
                        const Vec3 c1 = body.partPose(k, p.derivative(0, t + dt), R1).position;
                        EXPECT_LE((c1 - c0).norm() / dt, bound + 1e-6) << "part " << k;
                    }
                    ++checked;
                }
            }
        return {worst, checked};
    }
}  // namespace

TEST(CompoundBody, ReachCentreAndPartsFollowTheAttitude)
{
    const CompoundBody body = quadrotor();
    EXPECT_NEAR(body.reach(), std::hypot(0.25, 0.02) + 0.12, 1e-12);
    double farthest = 0.0;
    for (const BodyPart &p : body.parts())
        farthest = std::max(farthest, p.offset.norm() + p.shape.reach());
    EXPECT_DOUBLE_EQ(body.reach(), farthest);
    EXPECT_DOUBLE_EQ(body.centralRadius(), 0.1);
    EXPECT_DOUBLE_EQ(body.minSemiAxis(), 0.04);  // the rotor discs' half height
    EXPECT_FALSE(body.isSingleEllipsoid());
    EXPECT_TRUE(body.hasOffAxisParts());
    // an ellipsoid is the compound of one part at the centre
    const CompoundBody one = EllipsoidBody(0.3, 0.1);
    EXPECT_TRUE(one.isSingleEllipsoid());
    EXPECT_DOUBLE_EQ(one.reach(), 0.3);
    EXPECT_DOUBLE_EQ(one.centralRadius(), 0.1);
    // no part at the centre: no central ball
    const CompoundBody ring({{SphereBody(0.1), Vec3(0.2, 0, 0)}, {SphereBody(0.1), Vec3(-0.2, 0, 0)}});
    EXPECT_EQ(ring.centralRadius(), 0.0);
    const CompoundBody stack({{SphereBody(0.1), Vec3(0, 0, 0.2)}});
    EXPECT_FALSE(stack.isSingleEllipsoid());
    EXPECT_FALSE(stack.hasOffAxisParts());

    // contains(): some part holds the point, each part at p + R o with its axis along z_B
    flatlattice::test::Random rng(21);
    for (int i = 0; i < 2000; ++i)
    {
        const Vec3 p = rng.vector(1.0, 3), a = rng.vector(8.0, 3), q = p + rng.vector(0.45, 3);
        const Eigen::Matrix3d R = CompoundBody::rotation(a);
        ASSERT_TRUE(R.col(2).isApprox(flatlattice::Flatness::thrustDirection(a)));
        bool inSome = false;
        for (const BodyPart &part : body.parts())
        {
            // the definition: q = p + R (o + diag(r, r, h) x), |x| <= 1
            const Vec3 x = R.transpose() * (q - p) - part.offset;
            const double r = part.shape.radius(), h = part.shape.halfHeight();
            inSome = inSome || (x.x() / r) * (x.x() / r) + (x.y() / r) * (x.y() / r) + (x.z() / h) * (x.z() / h) <= 1.0;
        }
        EXPECT_EQ(body.contains(p, R, q), inSome) << i;
    }
    // at hover the arms lie level along the diagonals
    EXPECT_TRUE(body.contains(Vec3::Zero(), CompoundBody::rotation(Vec3::Zero(), false), Vec3(0.25, 0.25, 0.02)));
    EXPECT_FALSE(body.contains(Vec3::Zero(), CompoundBody::rotation(Vec3::Zero(), false), Vec3(0.3, 0.0, 0.0)));
}

TEST(CompoundBody, RejectsBadParts)
{
    EXPECT_THROW(CompoundBody(std::vector<BodyPart>{}), std::invalid_argument);
    const std::string message = flatlattice::test::invalidArgumentOf(
        [] {
            CompoundBody({{SphereBody(0.1), Vec3::Zero()}, {SphereBody(0.1), Vec3(0, std::nan(""), 0)}});
        });
    EXPECT_NE(message.find("body part 1 offset"), std::string::npos) << message;
}

TEST(CompoundBody, TheRateBoundCoversAYawThatTurns)
{
    // With the yaw turning at a constant rate r the frame turns at |omega| <= sqrt(w^2 + (w + |r|)^2
    // / cos^2 tilt), along random acceleration, jerk and snap primitives (at acceleration control
    // z_B is fixed inside a primitive, w = 0, and only the yaw turns the frame).
    flatlattice::test::Random rng(81);
    const CompoundBody body = quadrotor();
    const auto [worst, checked] = compareRateOfTurn(body, rng, 2, 4, 300, 3.0);
    std::printf("rate of turn with yaw against its bound: at most %.3f of it, %d instants\n", worst, checked);
    EXPECT_GT(checked, 10000);
    EXPECT_GT(worst, 0.5);
    // a turning yaw moves the off-axis parts even at a fixed z_B; parts on the axis do not move
    EXPECT_DOUBLE_EQ(body.pointSpeedBound(2.0, 0.0, 0.0, 1.5), 2.0 + 1.5 * body.parts()[1].offset.norm());
    const CompoundBody stack({{SphereBody(0.1), Vec3(0, 0, 0.2)}});
    EXPECT_EQ(stack.pointSpeedBound(2.0, 0.0, 0.3, 1.5), 2.0);
    // at hover (no acceleration held) the yaw turns the frame about the world z axis
    const Eigen::Matrix3d Rz = CompoundBody::rotation(Vec3::Zero(), false, 0.5 * kPi);
    EXPECT_LT((Rz * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
}

TEST(CompoundBody, TheRateBoundCoversTheTurnOfTheWholeBody)
{
    // With yaw held, the frame turns at |omega| <= w sqrt(1 + 1/cos^2 tilt), w the rate of z_B:
    // finite differences of R along random jerk and snap primitives stay below the bound, and a
    // part's centre moves no faster than pointSpeedBound says.
    flatlattice::test::Random rng(8);
    const CompoundBody body = quadrotor();
    const auto [worst, checked] = compareRateOfTurn(body, rng, 3, 4, 400, 0.0);
    std::printf("rate of turn against its bound: at most %.3f of it, %d instants\n", worst, checked);
    EXPECT_GT(checked, 10000);
    EXPECT_GT(worst, 0.5);  // the bound is not loose by orders of magnitude
    // a fixed attitude (w = 0): every point moves with the centre; a tilt of 90 degrees while
    // turning cannot be bounded for parts off the axis
    EXPECT_EQ(body.pointSpeedBound(2.0, 0.0, 3.0), 2.0);
    EXPECT_TRUE(std::isinf(body.pointSpeedBound(2.0, 1.0, 0.5 * kPi)));
    const CompoundBody stack({{SphereBody(0.1), Vec3(0, 0, 0.2)}});
    EXPECT_DOUBLE_EQ(stack.pointSpeedBound(2.0, 1.0, 0.5 * kPi), 2.0 + 0.2 + 0.1);
}
