#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/FclObstacles.h"
#include "flatlattice/collision/PointCloudObstacles.h"
#include "flatlattice/core/Flatness.h"
#include "flatlattice/io/PointCloudIO.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "AuthorsRule.h"
#include "Queries.h"
#include "TestUtil.h"
#include "collision/EllipsoidCheckerProbe.h"

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/util/Console.h>
#include "ompl/OmplCompat.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>

namespace ob = ompl::base;
using flatlattice::BodyPose;
using flatlattice::EllipsoidBody;
using flatlattice::EllipsoidCheckSettings;
using flatlattice::EllipsoidValidityChecker;
using flatlattice::FlatLimits;
using flatlattice::FlatState;
using flatlattice::FlatStateSpace;
using flatlattice::PointCloudObstacles;
using flatlattice::Primitive;
using flatlattice::PrimitiveCheck;
using flatlattice::Vec3;

namespace
{
    constexpr double kOracleStep = 1e-3;  // seconds: the dense oracle's time step

    ob::SpaceInformationPtr makeSi(unsigned int order, double size = 6.0)
    {
        auto space = std::make_shared<FlatStateSpace>(3, order, FlatLimits{10.0, 20.0, 100.0});
        space->setPositionBounds(Vec3(-size, -size, -size), Vec3(size, size, size));
        auto si = std::make_shared<ob::SpaceInformation>(space);
        return si;
    }

    /// Oracle: brute force over every point of the cloud near the primitive, every part of the body
    /// (an ellipsoid is one part) at 1 ms steps.
    bool collidesDense(const Primitive &p, const flatlattice::CompoundBody &body, const std::vector<Vec3> &cloud)
    {
        Vec3 lo, hi;
        p.range(0, lo, hi);
        std::vector<Vec3> near;
        for (const Vec3 &q : cloud)
            if (((q - lo).array() >= -body.reach()).all() && ((hi - q).array() >= -body.reach()).all())
                near.push_back(q);
        const int steps = static_cast<int>(std::ceil(p.duration() / kOracleStep));
        for (int i = 0; i <= steps && !near.empty(); ++i)
        {
            const double t = std::min(p.duration(), i * kOracleStep);
            const bool tilted = p.order() >= 2;
            const Eigen::Matrix3d R = flatlattice::CompoundBody::rotation(p.derivative(2, t), tilted);
            for (const Vec3 &q : near)
                if (body.contains(p.derivative(0, t), R, q))
                    return true;
        }
        return false;
    }

    struct Rates
    {
        int colliding = 0, free = 0, missed = 0, rejectedFree = 0;
        /// Sampled mode: rejected primitives the 1 ms oracle calls free but whose body touches a point
        /// at one of the checker's own instants (a contact briefer than the oracle's step)
        int rejectedBetweenOracleSteps = 0;
    };

    Rates runPrimitives(PrimitiveCheck mode, int count, unsigned int seed)
    {
        flatlattice::test::Random rng(seed);
        Rates rates;
        const EllipsoidBody body(0.3, 0.1);
        const int perCloud = 500;
        for (int c = 0; c < count / perCloud; ++c)
        {
            std::vector<Vec3> pts;
            for (int i = 0; i < 150; ++i)
                pts.emplace_back(rng.uniform(-1, 5), rng.uniform(-1, 5), rng.uniform(-1, 5));
            auto cloud = std::make_shared<PointCloudObstacles>(pts);
            for (unsigned int order = 1; order <= 4; ++order)
            {
                EllipsoidCheckSettings settings;
                settings.mode = mode;
                EllipsoidValidityChecker checker(makeSi(order), body, cloud, settings);
                for (int i = 0; i < perCloud / 4; ++i)
                {
                    const Primitive p = flatlattice::test::randomPrimitive(rng, order);
                    const bool truth = collidesDense(p, body, pts);
                    const bool valid = checker.isPrimitiveValid(p);
                    if (truth)
                    {
                        ++rates.colliding;
                        rates.missed += valid;
                    }
                    else
                    {
                        ++rates.free;
                        rates.rejectedFree += !valid;
                        if (!valid && mode == PrimitiveCheck::Sampled)
                        {
                            unsigned int instants = 0;
                            double delta = 0.0;
                            flatlattice::detail::EllipsoidCheckerProbe::samplingFor(checker, p, instants, delta);
                            bool seen = false;
                            for (unsigned int k = 0; k < instants && !seen; ++k)
                            {
                                const BodyPose pose = flatlattice::detail::EllipsoidCheckerProbe::poseAt(
                                    checker, p, p.duration() * k / (instants - 1));
                                for (const Vec3 &q : pts)
                                    seen = seen || body.contains(pose, q);
                            }
                            rates.rejectedBetweenOracleSteps += seen;
                        }
                    }
                }
            }
        }
        return rates;
    }
}  // namespace

TEST(EllipsoidChecker, CertifiedModeMissesNothingOnTenThousandPrimitives)
{
    const Rates r = runPrimitives(PrimitiveCheck::Certified, 10000, 4242);
    std::printf("certified: %d colliding (dense oracle), %d missed; %d free, %d of them rejected (%.1f %%)\n",
                r.colliding, r.missed, r.free, r.rejectedFree, 100.0 * r.rejectedFree / std::max(1, r.free));
    EXPECT_EQ(r.missed, 0);
    EXPECT_GT(r.colliding, 1000);
    EXPECT_GT(r.free, 1000);
    EXPECT_LT(r.rejectedFree, r.free / 4);  // conservative, not useless
}

TEST(EllipsoidChecker, SampledModeMissRateIsMeasured)
{
    // The paper's method on the same primitives: misses are possible; measured, not asserted zero.
    const Rates r = runPrimitives(PrimitiveCheck::Sampled, 10000, 4242);
    std::printf("sampled: %d colliding (dense oracle), %d missed (%.2f %%); %d free, %d rejected\n", r.colliding,
                r.missed, 100.0 * r.missed / std::max(1, r.colliding), r.free, r.rejectedFree);
    // a contact it sees is real: the 1 ms oracle sees it too, unless it is briefer than 1 ms and
    // falls between the oracle's steps (then the body touches a point at the checker's own instant)
    EXPECT_EQ(r.rejectedFree, r.rejectedBetweenOracleSteps);
    EXPECT_LE(r.rejectedFree, 10);
    EXPECT_LT(r.missed, r.colliding / 5);
}

TEST(EllipsoidChecker, CertifiedModeAgainstFclSpheresWithAnExactOracle)
{
    // FCL spheres: the body at t touches sphere (c, R) exactly when distance(body(t), c) <= R.
    flatlattice::test::Random rng(77);
    const EllipsoidBody body(0.35, 0.1);
    auto fcl = std::make_shared<flatlattice::FclObstacles>();
    std::vector<std::pair<Vec3, double>> balls;
    for (int i = 0; i < 25; ++i)
    {
        balls.emplace_back(Vec3(rng.uniform(0, 4), rng.uniform(0, 4), rng.uniform(0, 4)), rng.uniform(0.05, 0.3));
        fcl->addSphere(balls.back().first, balls.back().second);
    }
    int colliding = 0;
    for (unsigned int order = 1; order <= 4; ++order)
    {
        EllipsoidValidityChecker checker(makeSi(order), body, fcl);
        for (int i = 0; i < 150; ++i)
        {
            const Primitive p = flatlattice::test::randomPrimitive(rng, order);
            bool truth = false;
            for (double t = 0; t <= p.duration() && !truth; t += kOracleStep)
            {
                const BodyPose pose = EllipsoidBody::pose(p.derivative(0, t), p.derivative(2, t), order >= 2);
                for (const auto &[c, R] : balls)
                    truth = truth || ((c - pose.position).norm() <= R + body.reach() && body.distance(pose, c) <= R);
            }
            colliding += truth;
            if (truth)
            {
                EXPECT_FALSE(checker.isPrimitiveValid(p)) << "order " << order << " case " << i;
            }
        }
    }
    EXPECT_GT(colliding, 100);
}

TEST(EllipsoidChecker, SamplingBoundCoversTheMotion)
{
    // delta = (v + w reach) T / (2 n): check the rate bound w against finite differences of z_B.
    flatlattice::test::Random rng(3);
    for (unsigned int order = 3; order <= 4; ++order)
        for (int i = 0; i < 300; ++i)
        {
            const Primitive p = flatlattice::test::randomPrimitive(rng, order);
            const double w = EllipsoidValidityChecker::attitudeRateBound(p);
            const double dt = 1e-4;
            for (double t = 0; t + dt <= p.duration(); t += 0.01)
            {
                const Vec3 z0 = flatlattice::Flatness::thrustDirection(p.derivative(2, t));
                const Vec3 z1 = flatlattice::Flatness::thrustDirection(p.derivative(2, t + dt));
                const double angle = std::acos(std::min(1.0, z0.dot(z1)));
                ASSERT_LE(angle / dt, w * (1 + 1e-6) + 1e-6) << "order " << order << " t " << t;
            }
        }
    const Primitive hover(FlatState{}, Vec3(1, 0, 0), 1.0, 2, 3);
    EXPECT_EQ(EllipsoidValidityChecker::attitudeRateBound(hover), 0.0);
    // through free fall: a + g e3 passes through zero
    FlatState falling;
    falling.a() = Vec3(0, 0, -flatlattice::kGravity + 1.0);
    const Primitive fall(falling, Vec3(0, 0, -2.0), 1.0, 3, 3);
    EXPECT_TRUE(std::isinf(EllipsoidValidityChecker::attitudeRateBound(fall)));
    auto cloud = std::make_shared<PointCloudObstacles>(std::vector<Vec3>{Vec3(100, 100, 100)});
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    EllipsoidValidityChecker checker(makeSi(3, 200), EllipsoidBody(0.3, 0.1), cloud);
    EXPECT_FALSE(checker.isPrimitiveValid(fall));
}

TEST(EllipsoidChecker, StatesUseTheirAttitudeOrHover)
{
    // a wall of points at y = +-0.2: the upright disc (r = 0.35) touches it, rolled 90 degrees it does not
    std::vector<Vec3> pts;
    for (double x = -1; x <= 1; x += 0.02)
        for (double z = -1; z <= 1; z += 0.02)
        {
            pts.emplace_back(x, -0.2, z);
            pts.emplace_back(x, 0.2, z);
        }
    auto cloud = std::make_shared<PointCloudObstacles>(pts);
    const EllipsoidBody disc(0.35, 0.1);
    for (unsigned int order : {2u, 3u})
    {
        auto si = makeSi(order);
        auto checker = std::make_shared<EllipsoidValidityChecker>(si, disc, cloud);
        si->setStateValidityChecker(checker);
        si->setup();
        auto space = si->getStateSpace()->as<FlatStateSpace>();
        ob::ScopedState<FlatStateSpace> s(si->getStateSpace());
        FlatState fs;
        fs.a() = Vec3(0, 15.0, -flatlattice::kGravity);  // thrust along +y: rolled by 90 degrees
        space->setFlatState(s.get(), fs);
        EXPECT_EQ(si->isValid(s.get()), order >= 3) << "order " << order;  // order 2 holds no acceleration
        EXPECT_NEAR(checker->clearance(s.get()), order >= 3 ? 0.1 : 0.0, 1e-9);
        fs.p() = Vec3(0, 0, 7);  // out of bounds
        space->setFlatState(s.get(), fs);
        EXPECT_FALSE(si->isValid(s.get()));
    }
}

namespace
{
    using flatlattice::BodyPart;
    using flatlattice::CompoundBody;

    /// Four rotor discs at the ends of 0.25 m arms (X configuration) around a central sphere.
    CompoundBody quadrotorFrame()
    {
        const double arm = 0.25 / std::sqrt(2.0);
        std::vector<BodyPart> parts{{flatlattice::SphereBody(0.1), Vec3::Zero()}};
        for (const double sx : {-1.0, 1.0})
            for (const double sy : {-1.0, 1.0})
                parts.push_back({EllipsoidBody(0.12, 0.04), Vec3(sx * arm, sy * arm, 0.02)});
        return CompoundBody(parts);
    }

}  // namespace

TEST(EllipsoidChecker, CompoundBodyCertifiedModeMissesNothing)
{
    // The quadrotor frame along random primitives of every order through random clouds: no
    // primitive the dense oracle sees touch a point is called valid.
    flatlattice::test::Random rng(5150);
    const CompoundBody body = quadrotorFrame();
    int colliding = 0, missed = 0, free = 0, rejectedFree = 0;
    for (int c = 0; c < 8; ++c)
    {
        std::vector<Vec3> pts;
        for (int i = 0; i < 150; ++i)
            pts.emplace_back(rng.uniform(-1, 5), rng.uniform(-1, 5), rng.uniform(-1, 5));
        auto cloud = std::make_shared<PointCloudObstacles>(pts);
        for (unsigned int order = 1; order <= 4; ++order)
        {
            ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);  // (primitives through free fall are refused, logged)
            EllipsoidValidityChecker checker(makeSi(order), body, cloud);
            for (int i = 0; i < 125; ++i)
            {
                const Primitive p = flatlattice::test::randomPrimitive(rng, order);
                const bool truth = collidesDense(p, body, pts);
                const bool valid = checker.isPrimitiveValid(p);
                colliding += truth;
                missed += truth && valid;
                free += !truth;
                rejectedFree += !truth && !valid;
            }
        }
    }
    std::printf("compound certified: %d colliding (dense oracle), %d missed; %d free, %d of them rejected\n", colliding,
                missed, free, rejectedFree);
    EXPECT_EQ(missed, 0);
    EXPECT_GT(colliding, 500);
    EXPECT_GT(free, 500);
    EXPECT_LT(rejectedFree, free / 3);  // conservative, not useless
}

TEST(EllipsoidChecker, CompoundBodyCatchesEveryPointItPassesThrough)
{
    // Adversarial: one obstacle point just inside a random part of the body at a random instant
    // (mostly between the checker's instants, where only the growth by the motion bound covers
    // it). Every such primitive must be refused, whatever the part and the attitude.
    flatlattice::test::Random rng(31337);
    const CompoundBody body = quadrotorFrame();
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    int tried = 0;
    for (unsigned int order = 2; order <= 4; ++order)
        for (int i = 0; i < 1500; ++i)
        {
            const Primitive p = flatlattice::test::randomPrimitive(rng, order);
            // a coarse certified margin (few instants, much growth): halfway between two instants
            // the growth alone has to cover the body
            EllipsoidCheckSettings settings;
            settings.certifiedMargin = 0.05;
            auto empty = std::make_shared<PointCloudObstacles>(std::vector<Vec3>{});
            unsigned int instants = 0;
            double delta = 0.0;
            flatlattice::detail::EllipsoidCheckerProbe::samplingFor(
                EllipsoidValidityChecker(makeSi(order, 50.0), body, empty, settings), p, instants, delta);
            if (instants < 2 || instants > settings.maxSamples)
                continue;
            const double interval = p.duration() / (instants - 1);
            const double t = interval * (std::floor(rng.uniform(0.0, instants - 1.0)) + 0.5);
            const Eigen::Matrix3d R = CompoundBody::rotation(p.derivative(2, t));
            const std::size_t k = static_cast<std::size_t>(rng.uniform(0.0, 4.999));
            const BodyPart &part = body.parts()[k];
            Vec3 x = rng.vector(1.0, 3);
            if (x.norm() < 1e-3)
                continue;
            x *= 0.999 / std::max(1.0, x.norm());
            const Vec3 local(part.shape.radius() * x.x(), part.shape.radius() * x.y(), part.shape.halfHeight() * x.z());
            const Vec3 q = p.derivative(0, t) + R * (part.offset + local);
            ASSERT_TRUE(body.contains(p.derivative(0, t), R, q));
            auto cloud = std::make_shared<PointCloudObstacles>(std::vector<Vec3>{q});
            EllipsoidValidityChecker checker(makeSi(order, 50.0), body, cloud, settings);
            EXPECT_FALSE(checker.isPrimitiveValid(p)) << "order " << order << " case " << i << " part " << k;
            ++tried;
        }
    std::printf("compound, one point inside a part halfway between instants: %d primitives, all to be refused\n",
                tried);
    EXPECT_GT(tried, 3500);
}

TEST(EllipsoidChecker, CompoundBodyStatesAndTheCentralBall)
{
    // states: valid exactly when no cloud point lies in a part at the state's attitude (yaw 0)
    flatlattice::test::Random rng(99);
    std::vector<Vec3> pts;
    for (int i = 0; i < 400; ++i)
        pts.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    auto cloud = std::make_shared<PointCloudObstacles>(pts);
    const CompoundBody body = quadrotorFrame();
    auto si = makeSi(3);
    auto checker = std::make_shared<EllipsoidValidityChecker>(si, body, cloud);
    auto space = si->getStateSpace()->as<FlatStateSpace>();
    ob::ScopedState<FlatStateSpace> s(si->getStateSpace());
    int invalid = 0;
    for (int i = 0; i < 3000; ++i)
    {
        FlatState fs;
        fs.p() = rng.vector(1.0, 3);
        fs.a() = rng.vector(8.0, 3);
        space->setFlatState(s.get(), fs);
        const Eigen::Matrix3d R = CompoundBody::rotation(fs.a());
        bool touching = false;
        for (const Vec3 &q : pts)
            touching = touching || body.contains(fs.p(), R, q);
        ASSERT_EQ(checker->isValid(s.get()), !touching) << i;
        invalid += touching;
        EXPECT_EQ(checker->clearance(s.get()) == 0.0, touching) << i;
    }
    EXPECT_GT(invalid, 300);
    EXPECT_LT(invalid, 2700);
    // the geodesic bound's ball is the central part's; a body with no part at its centre has none
    EXPECT_DOUBLE_EQ(checker->freeSpaceScale(), 0.1);
    const CompoundBody ring(
        {{flatlattice::SphereBody(0.1), Vec3(0.2, 0, 0)}, {flatlattice::SphereBody(0.1), Vec3(-0.2, 0, 0)}});
    EXPECT_EQ(EllipsoidValidityChecker(si, ring, cloud).freeSpaceScale(), 0.0);
}

TEST(EllipsoidChecker, StateFlightLimitsRefuseWhatLatticePlannerRefuses)
{
    // thrust 0.3 g .. 2.5 g and a tilt of 60 degrees at the states of a jerk space; none at
    // acceleration control, whose states hold no acceleration
    auto cloud = std::make_shared<PointCloudObstacles>(std::vector<Vec3>{Vec3(50, 50, 50)});
    EllipsoidCheckSettings limits;
    limits.thrustMin = 0.3 * flatlattice::kGravity;
    limits.thrustMax = 2.5 * flatlattice::kGravity;
    limits.tiltMaxDeg = 60.0;
    flatlattice::test::Random rng(60);
    for (unsigned int order : {2u, 3u, 4u})
    {
        auto si = makeSi(order);
        EllipsoidValidityChecker checker(si, EllipsoidBody(0.3, 0.1), cloud, limits);
        auto space = si->getStateSpace()->as<FlatStateSpace>();
        ob::ScopedState<FlatStateSpace> s(si->getStateSpace());
        int refused = 0;
        for (int i = 0; i < 2000; ++i)
        {
            FlatState fs;
            fs.p() = rng.vector(1.0, 3);
            fs.a() = rng.vector(15.0, 3);
            space->setFlatState(s.get(), fs);
            const double f = (fs.a() + Vec3(0, 0, flatlattice::kGravity)).norm();
            const double tilt = flatlattice::Flatness::tilt(fs.a()) * 180.0 / 3.14159265358979323846;
            const bool within = f >= limits.thrustMin && f <= limits.thrustMax && tilt <= 60.0;
            ASSERT_EQ(checker.isValid(s.get()), order < 3 || within)
                << "order " << order << " thrust " << f << " tilt " << tilt;
            refused += !within;
        }
        EXPECT_GT(refused, 200);
    }
    for (auto bad : {std::pair<double, double>{-1.0, 10.0}, {5.0, 4.0}, {0.0, 0.0}, {0.0, std::nan("")}})
    {
        EllipsoidCheckSettings s;
        s.thrustMin = bad.first;
        s.thrustMax = bad.second;
        EXPECT_THROW(EllipsoidValidityChecker(makeSi(3), EllipsoidBody(0.3, 0.1), cloud, s), std::invalid_argument);
    }
    for (const double tilt : {0.0, -5.0, 181.0, std::nan("")})
    {
        EllipsoidCheckSettings s;
        s.tiltMaxDeg = tilt;
        EXPECT_THROW(EllipsoidValidityChecker(makeSi(3), EllipsoidBody(0.3, 0.1), cloud, s), std::invalid_argument);
    }
}

TEST(EllipsoidChecker, StateHeadingRefusesWhatTheFieldOfViewRefuses)
{
    // the heading within 30 degrees of the horizontal velocity above 0.5 m/s, at the states of a
    // space with yaw (brute force: the angle from atan2); a space without yaw has no heading
    auto cloud = std::make_shared<PointCloudObstacles>(std::vector<Vec3>{Vec3(50, 50, 50)});
    EllipsoidCheckSettings heading;
    heading.headingHalfAngleDeg = 30.0;
    heading.headingMinSpeed = 0.5;
    auto space = std::make_shared<FlatStateSpace>(3, 2, flatlattice::FlatLimits{5.0, 10.0, 100.0}, true);
    space->setPositionBounds(Vec3::Constant(-5.0), Vec3::Constant(5.0));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    EllipsoidValidityChecker checker(si, EllipsoidBody(0.3, 0.1), cloud, heading);
    ob::ScopedState<FlatStateSpace> s(space);
    flatlattice::test::Random rng(61);
    int refused = 0;
    for (int i = 0; i < 2000; ++i)
    {
        FlatState fs;
        fs.p() = rng.vector(1.0, 3);
        fs.v() = rng.vector(2.0, 3);
        fs.yaw = rng.uniform(-3.0, 3.0);
        space->setFlatState(s.get(), fs);
        const double off = std::abs(std::remainder(std::atan2(fs.v().y(), fs.v().x()) - fs.yaw, 2.0 * M_PI));
        const bool within = std::hypot(fs.v().x(), fs.v().y()) <= 0.5 || off <= 30.0 * M_PI / 180.0;
        ASSERT_EQ(checker.isValid(s.get()), within) << "yaw " << fs.yaw << " off by " << off;
        refused += !within;
    }
    EXPECT_GT(refused, 500);
    FlatState lost;
    lost.yaw = std::nan("");
    space->setFlatState(s.get(), lost);
    s.get()->as<FlatStateSpace::StateType>()->values[space->getDimension() - 1] = std::nan("");  // the yaw, last
    EXPECT_FALSE(EllipsoidValidityChecker(si, EllipsoidBody(0.3, 0.1), cloud).isValid(s.get()));
    FlatState away;
    away.v() = Vec3(1, 0, 0);
    away.yaw = 2.0;
    const ob::SpaceInformationPtr plainSi = makeSi(2);
    ob::ScopedState<FlatStateSpace> plain(plainSi->getStateSpace());
    plainSi->getStateSpace()->as<FlatStateSpace>()->setFlatState(plain.get(), away);
    EXPECT_TRUE(EllipsoidValidityChecker(plainSi, EllipsoidBody(0.3, 0.1), cloud, heading).isValid(plain.get()));
    for (const double angle : {0.0, -5.0, 181.0, std::nan("")})
    {
        EllipsoidCheckSettings bad;
        bad.headingHalfAngleDeg = angle;
        EXPECT_THROW(EllipsoidValidityChecker(si, EllipsoidBody(0.3, 0.1), cloud, bad), std::invalid_argument);
    }
    for (const double speed : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    {
        EllipsoidCheckSettings bad;
        bad.headingMinSpeed = speed;
        EXPECT_THROW(EllipsoidValidityChecker(si, EllipsoidBody(0.3, 0.1), cloud, bad), std::invalid_argument);
    }
}

TEST(EllipsoidChecker, BadInput)
{
    auto si = makeSi(3);
    auto cloud = std::make_shared<PointCloudObstacles>(std::vector<Vec3>{});
    const EllipsoidBody body(0.3, 0.1);
    EXPECT_THROW(EllipsoidValidityChecker(si, body, nullptr), std::invalid_argument);
    EllipsoidCheckSettings s;
    s.samples = 1;
    EXPECT_THROW(EllipsoidValidityChecker(si, body, cloud, s), std::invalid_argument);
    s = {};
    s.certifiedMargin = -1;
    EXPECT_THROW(EllipsoidValidityChecker(si, body, cloud, s), std::invalid_argument);
    auto so2 = std::make_shared<ob::SpaceInformation>(std::make_shared<ob::RealVectorStateSpace>(5));
    EXPECT_THROW(EllipsoidValidityChecker(so2, body, cloud), std::invalid_argument);
}

TEST(EllipsoidChecker, SharedByThreadsGivesTheSerialAnswers)
{
    // one checker over a point cloud and FCL geometry, queried from four threads at once
    flatlattice::test::Random rng(21);
    std::vector<Vec3> pts;
    for (int i = 0; i < 400; ++i)
        pts.emplace_back(rng.uniform(-1, 5), rng.uniform(-1, 5), rng.uniform(-1, 5));
    auto fcl = std::make_shared<flatlattice::FclObstacles>();
    fcl->addBox(Vec3(2, 2, 2), Vec3(0.5, 3, 0.5));
    fcl->addSphere(Vec3(1, 3, 1), 0.4);
    fcl->addCylinder(Vec3(3, 1, 2), 0.2, 3.0);
    auto group = std::make_shared<flatlattice::ObstacleGroup>(
        std::vector<flatlattice::ObstaclesPtr>{std::make_shared<PointCloudObstacles>(pts), fcl});
    const EllipsoidValidityChecker checker(makeSi(3), EllipsoidBody(0.3, 0.1), group);
    std::vector<Primitive> prims;
    for (int i = 0; i < 600; ++i)
        prims.push_back(flatlattice::test::randomPrimitive(rng, 3));
    std::vector<char> serial(prims.size());
    for (std::size_t i = 0; i < prims.size(); ++i)
        serial[i] = checker.isPrimitiveValid(prims[i]);
    std::vector<std::vector<char>> parallel(4, std::vector<char>(prims.size()));
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back(
            [&, t]
            {
                for (std::size_t i = 0; i < prims.size(); ++i)
                    parallel[t][i] = checker.isPrimitiveValid(prims[(i + 150 * t) % prims.size()]);
            });
    for (auto &th : threads)
        th.join();
    for (int t = 0; t < 4; ++t)
        for (std::size_t i = 0; i < prims.size(); ++i)
            ASSERT_EQ(parallel[t][i], serial[(i + 150 * t) % prims.size()]) << "thread " << t << " case " << i;
    const auto valid = std::count(serial.begin(), serial.end(), 1);
    EXPECT_GT(valid, 50);
    EXPECT_LT(valid, 550);
}

// The cost criterion on the authors' skir query: our plan (the default sampled check, the
// authors' per-axis goal test) costs no more than the least any search can return under a replica of
// the authors' acceptance rule for primitives (their sampling and bounds test), i.e. the lattice
// optimum under that rule, found by Dijkstra. Budgets in expansions.
TEST(EllipsoidValidityChecker, SkirPlanCostsNoMoreThanTheAuthorsRuleAllows)
{
    namespace ob = ompl::base;
    const auto points =
        flatlattice::readPointCloud(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/skir_cloud.ply");
    const auto cloud = std::make_shared<PointCloudObstacles>(points);
    const EllipsoidBody body(0.3, 0.1);
    auto solve = [&](const ob::SpaceInformationPtr &si, double epsilon)
    {
        flatlattice::LatticePlanner planner(si);
        const auto pdef = flatlattice::bench::skirQuery(si, planner);
        planner.setGoalPositionNorm(0);
        planner.setEpsilon(epsilon);
        planner.setMaxExpansions(50000);
        planner.setup();
        EXPECT_EQ(planner.solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
        return planner.getTrajectory() ? planner.getTrajectory()->cost(planner.getRho())
                                       : std::numeric_limits<double>::infinity();
    };
    auto space = std::make_shared<FlatStateSpace>(3, 2, FlatLimits{2.0, 1.0, 1.0});
    space->setPositionBounds(Vec3(0, 0, 0), Vec3(10, 10, 6));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<EllipsoidValidityChecker>(si, body, cloud));
    si->setup();
    const double ours = solve(si, 1.0);

    // the rule tests the bounds itself (at three instants): the planner's are wider
    auto wide = std::make_shared<FlatStateSpace>(3, 2, FlatLimits{2.0, 1.0, 1.0});
    wide->setPositionBounds(Vec3(-2, -2, -2), Vec3(12, 12, 8));
    auto ruleSi = std::make_shared<ob::SpaceInformation>(wide);
    ruleSi->setStateValidityChecker(
        std::make_shared<flatlattice::bench::AuthorsRuleChecker>(ruleSi, body, cloud, Vec3(0, 0, 0), Vec3(10, 10, 6)));
    ruleSi->setup();
    const double optimumUnderTheirRule = solve(ruleSi, 0.0);
    std::printf("skir: our cost %.4f, the lattice optimum under the authors' rule %.4f\n", ours, optimumUnderTheirRule);
    EXPECT_LE(ours, optimumUnderTheirRule * (1 + 1e-12));
    EXPECT_NEAR(solve(ruleSi, 1.0), optimumUnderTheirRule, 1e-9 * optimumUnderTheirRule);
}

// blocksCentre is certain: wherever it says a ball of centres is blocked, every centre in it, with
// any attitude, is in collision; the sampled mode certifies nothing.
TEST(EllipsoidValidityChecker, BlocksCentreOnlyWhereNoValidCentreLies)
{
    flatlattice::test::Random rng;
    auto si = makeSi(3);
    std::vector<Vec3> points;
    for (int i = 0; i < 300; ++i)
        points.push_back(rng.vector(2.5, 3));
    const auto cloud = std::make_shared<PointCloudObstacles>(points);
    const EllipsoidBody body(0.35, 0.1);
    const EllipsoidValidityChecker checker(si, body, cloud);
    EXPECT_DOUBLE_EQ(checker.freeSpaceScale(), 0.1);
    auto space = si->getStateSpace()->as<FlatStateSpace>();
    ob::ScopedState<> st(si->getStateSpace());
    int blocked = 0;
    for (int k = 0; k < 3000; ++k)
    {
        const Vec3 c = points[static_cast<std::size_t>(rng.integer(0, 299))] + rng.vector(0.1, 3);  // near the cloud
        const double r = rng.uniform(0.0, 0.12);
        if (!checker.blocksCentre(c, r))
            continue;
        ++blocked;
        for (int j = 0; j < 20; ++j)
        {
            FlatState s;
            Vec3 d = rng.vector(1.0, 3);
            if (d.norm() > 1.0)
                d /= d.norm();
            s.p() = c + r * d;
            s.v() = rng.vector(1.0, 3);
            s.a() = rng.vector(8.0, 3);
            space->setFlatState(st.get(), s);
            ASSERT_FALSE(checker.isValid(st.get())) << "a valid centre at " << s.p().transpose();
        }
    }
    EXPECT_GT(blocked, 50);
    EllipsoidCheckSettings sampled;
    sampled.mode = PrimitiveCheck::Sampled;
    const EllipsoidValidityChecker loose(si, body, cloud, sampled);
    EXPECT_EQ(loose.freeSpaceScale(), 0.0);
    EXPECT_FALSE(loose.blocksCentre(points.front(), 0.0));
}

// The geodesic bound is admissible: at epsilon 1 the lattice optimum, as Dijkstra finds it, on
// random clutter; and a goal walled in ends the search at once as exhausted.
TEST(EllipsoidValidityChecker, GeodesicBoundKeepsEpsilonOneOptimal)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    flatlattice::test::Random rng(7);
    auto space = std::make_shared<FlatStateSpace>(2, 2, FlatLimits{2.0, 2.0, 4.0, flatlattice::LimitNorm::Infinity});
    space->setPositionBounds(Vec3(0, -2, 0), Vec3(6, 2, 0));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    auto plan = [&](const std::shared_ptr<PointCloudObstacles> &cloud, const Vec3 &goal, double epsilon, bool geodesic,
                    unsigned long long &expansions)
    {
        si->setStateValidityChecker(std::make_shared<EllipsoidValidityChecker>(si, EllipsoidBody(0.2, 0.2), cloud));
        si->setup();
        FlatState s, g;
        s.p() = Vec3(0.5, 0, 0);
        g.p() = goal;
        flatlattice::LatticePlanner planner(si);
        planner.setProblemDefinition(flatlattice::makeProblemDefinition(si, s, g, 0.3));
        planner.setTau(0.5);
        planner.setUMax(2.0);
        planner.setRho(5.0);
        planner.setEpsilon(epsilon);
        planner.setGeodesicBound(geodesic);
        planner.setMaxExpansions(400000);
        planner.setup();
        const auto status = planner.solve(ob::plannerNonTerminatingCondition());
        expansions = planner.expansions();
        return std::make_pair(status, planner.getTrajectory() ? planner.getTrajectory()->cost(5.0) : -1.0);
    };
    for (int trial = 0; trial < 4; ++trial)
    {
        std::vector<Vec3> points;
        for (int k = 0; k < 5; ++k)
        {
            const Vec3 centre(rng.uniform(1.5, 4.5), rng.uniform(-1.5, 1.5), 0.0);
            const double radius = rng.uniform(0.2, 0.5);
            for (double a = 0.0; a < 2 * M_PI; a += 0.05)
                points.emplace_back(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a), 0.0);
        }
        const auto cloud = std::make_shared<PointCloudObstacles>(points);
        unsigned long long dijkstra = 0, plain = 0, geodesic = 0;
        const auto optimum = plan(cloud, Vec3(5.5, 0, 0), 0.0, false, dijkstra);
        const auto withBound = plan(cloud, Vec3(5.5, 0, 0), 1.0, true, geodesic);
        const auto without = plan(cloud, Vec3(5.5, 0, 0), 1.0, false, plain);
        ASSERT_EQ(optimum.first, ob::PlannerStatus::EXACT_SOLUTION) << "trial " << trial;
        ASSERT_EQ(withBound.first, ob::PlannerStatus::EXACT_SOLUTION) << "trial " << trial;
        EXPECT_NEAR(withBound.second, optimum.second, 1e-9 * optimum.second) << "trial " << trial;
        EXPECT_NEAR(without.second, optimum.second, 1e-9 * optimum.second) << "trial " << trial;
        EXPECT_LE(geodesic, plain + plain / 20) << "trial " << trial;
    }
    // a ring of points around the goal: no valid centre reaches it
    std::vector<Vec3> ring;
    for (double a = 0.0; a < 2 * M_PI; a += 0.02)
        ring.emplace_back(4.5 + 0.8 * std::cos(a), 0.8 * std::sin(a), 0.0);
    const auto walled = std::make_shared<PointCloudObstacles>(ring);
    unsigned long long bounded = 0, unbounded = 0;
    EXPECT_EQ(plan(walled, Vec3(4.5, 0, 0), 1.0, true, bounded).first, flatlattice::detail::kExhaustedStatus);
    EXPECT_EQ(plan(walled, Vec3(4.5, 0, 0), 1.0, false, unbounded).first, flatlattice::detail::kExhaustedStatus);
    EXPECT_EQ(bounded, 0u);
    EXPECT_GT(unbounded, 100u);
}
