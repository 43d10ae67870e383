#include "flatlattice/core/Flatness.h"
#include "flatlattice/core/FlightLimits.h"
#include "flatlattice/core/Primitive.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

namespace ob = ompl::base;
using flatlattice::FlatLimits;
using flatlattice::Flatness;
using flatlattice::FlatState;
using flatlattice::FlatStateSpace;
using flatlattice::LatticePlanner;
using flatlattice::Primitive;
using flatlattice::Vec3;

namespace
{
    constexpr double kPi = 3.14159265358979323846;
    constexpr double kDt = 1e-4;  // the oracle's sampling step, s

    /// The oracle: a quantity sampled every kDt along the primitive, its best sample refined by
    /// golden-section search between the neighbouring samples (the quantity is smooth there).
    /// sign +1 for the maximum, -1 for the minimum.
    struct Sampled
    {
        double sampled;  // best of the samples alone
        double refined;  // after the local refinement
    };

    Sampled extremum(const Primitive &p, const std::function<double(double)> &q, double sign)
    {
        const double tau = p.duration();
        const int n = static_cast<int>(std::ceil(tau / kDt));
        double best = -std::numeric_limits<double>::infinity();
        int at = 0;
        for (int i = 0; i <= n; ++i)
        {
            const double v = sign * q(std::min(tau, i * kDt));
            if (v > best)
            {
                best = v;
                at = i;
            }
        }
        double lo = std::max(0.0, (at - 1) * kDt), hi = std::min(tau, (at + 1) * kDt);
        const double r = 0.5 * (std::sqrt(5.0) - 1.0);
        double refined = best;
        for (int k = 0; k < 80; ++k)
        {
            const double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
            const double f1 = sign * q(x1), f2 = sign * q(x2);
            refined = std::max({refined, f1, f2});
            if (f1 > f2)
                hi = x2;
            else
                lo = x1;
        }
        return {sign * best, sign * refined};
    }

    double thrustAt(const Primitive &p, double t)
    {
        return (p.derivative(2, t) + Vec3(0.0, 0.0, flatlattice::kGravity)).norm();
    }
    double tiltAt(const Primitive &p, double t)
    {
        return Flatness::tilt(p.derivative(2, t));
    }
    double rateAt(const Primitive &p, double t)
    {
        // yaw rate 0: the roll/pitch part of Flatness's exact body rates
        return Flatness::attitude(p.derivative(2, t), p.derivative(3, t)).bodyRates.head<2>().norm();
    }

    /// Random primitives of orders 2-4, some tilted past 90 degrees (a_z < -g), none near free fall
    /// (the oracle's refinement assumes a smooth quantity).
    Primitive randomFlightPrimitive(flatlattice::test::Random &rnd, unsigned int order)
    {
        for (;;)
        {
            FlatState s;
            s.v() = Vec3(rnd.uniform(-5, 5), rnd.uniform(-5, 5), rnd.uniform(-5, 5));
            if (order >= 3)
                s.a() = Vec3(rnd.uniform(-12, 12), rnd.uniform(-12, 12), rnd.uniform(-25, 12));
            if (order >= 4)
                s.j() = Vec3(rnd.uniform(-40, 40), rnd.uniform(-40, 40), rnd.uniform(-40, 40));
            const double scale = order == 2 ? 15.0 : order == 3 ? 60.0 : 300.0;
            Vec3 u(rnd.uniform(-scale, scale), rnd.uniform(-scale, scale), rnd.uniform(-scale, scale));
            if (order == 2)
                u.z() = rnd.uniform(-25, 12);
            const Primitive p(s, u, rnd.uniform(0.05, 0.4), order, 3);
            if (extremum(
                    p, [&](double t) { return thrustAt(p, t); }, -1.0)
                    .sampled > 1.0)
                return p;
        }
    }

    void expectClose(double exact, const Sampled &oracle, double sign, const char *what, int i)
    {
        // the exact extremum is never beaten by a sample, and matches the refined one
        EXPECT_GE(sign * exact, sign * oracle.refined - 1e-9 * std::abs(oracle.refined)) << what << " #" << i;
        EXPECT_NEAR(exact, oracle.refined, 1e-6 * std::max(1.0, std::abs(oracle.refined))) << what << " #" << i;
    }
}  // namespace

TEST(FlightLimits, ExactExtremaMatchDenseSampling)
{
    flatlattice::test::Random rnd;
    for (int i = 0; i < 2000; ++i)
    {
        const unsigned int order = 2 + static_cast<unsigned int>(i % 3);
        const Primitive p = randomFlightPrimitive(rnd, order);
        const flatlattice::ThrustRange r = flatlattice::thrustRange(p);
        expectClose(r.min,
                    extremum(
                        p, [&](double t) { return thrustAt(p, t); }, -1.0),
                    -1.0, "thrust min", i);
        expectClose(r.max,
                    extremum(
                        p, [&](double t) { return thrustAt(p, t); }, 1.0),
                    1.0, "thrust max", i);
        expectClose(flatlattice::maxTilt(p),
                    extremum(
                        p, [&](double t) { return tiltAt(p, t); }, 1.0),
                    1.0, "tilt", i);
        if (order >= 3)
            expectClose(flatlattice::maxBodyRate(p),
                        extremum(
                            p, [&](double t) { return rateAt(p, t); }, 1.0),
                        1.0, "body rate", i);
    }
}

TEST(FlightLimits, ChecksNeverPassAViolationNorFailAClearPass)
{
    flatlattice::test::Random rnd(flatlattice::test::kSeed + 1);
    int violating = 0, clear = 0;
    for (int i = 0; i < 2000; ++i)
    {
        const unsigned int order = 2 + static_cast<unsigned int>(i % 3);
        const Primitive p = randomFlightPrimitive(rnd, order);
        // a limit near the sampled extremum: either side of it
        const Sampled fmin = extremum(
            p, [&](double t) { return thrustAt(p, t); }, -1.0);
        const Sampled fmax = extremum(
            p, [&](double t) { return thrustAt(p, t); }, 1.0);
        const Sampled tilt = extremum(
            p, [&](double t) { return tiltAt(p, t); }, 1.0);
        const double lo = fmin.sampled * rnd.uniform(0.9, 1.1);
        const double hi = std::max(lo, fmax.sampled * rnd.uniform(0.9, 1.1));
        const bool thrustOk = flatlattice::withinThrust(p, lo, hi);
        if (fmin.sampled < lo * (1 - 1e-9) || fmax.sampled > hi * (1 + 1e-9))
        {
            EXPECT_FALSE(thrustOk) << "#" << i;
            ++violating;
        }
        if (fmin.refined > lo * (1 + 1e-6) && fmax.refined < hi * (1 - 1e-6))
        {
            EXPECT_TRUE(thrustOk) << "#" << i;
            ++clear;
        }
        const double tiltMax = std::min(kPi, tilt.sampled * rnd.uniform(0.9, 1.1));
        const bool tiltOk = flatlattice::withinTilt(p, tiltMax);
        if (tilt.sampled > tiltMax * (1 + 1e-9))
        {
            EXPECT_FALSE(tiltOk) << "#" << i;
        }
        if (tilt.refined < tiltMax * (1 - 1e-6))
        {
            EXPECT_TRUE(tiltOk) << "#" << i;
        }
        if (order >= 3)
        {
            const Sampled rate = extremum(
                p, [&](double t) { return rateAt(p, t); }, 1.0);
            const double w = rate.sampled * rnd.uniform(0.9, 1.1);
            const bool rateOk = flatlattice::withinBodyRate(p, w);
            if (rate.sampled > w * (1 + 1e-9))
            {
                EXPECT_FALSE(rateOk) << "#" << i;
            }
            if (rate.refined < w * (1 - 1e-6))
            {
                EXPECT_TRUE(rateOk) << "#" << i;
            }
        }
    }
    // both sides were exercised
    EXPECT_GT(violating, 500);
    EXPECT_GT(clear, 100);
}

TEST(FlightLimits, TiltBeyondNinetyDegrees)
{
    // falling faster than gravity while pushing sideways: thrust points below the horizon
    FlatState s;
    s.a() = Vec3(3.0, 0.0, -15.0);
    const Primitive p(s, Vec3::Zero(), 0.2, 3, 3);
    const double tilt = std::atan2(3.0, -15.0 + flatlattice::kGravity);
    EXPECT_NEAR(flatlattice::maxTilt(p), tilt, 1e-12);
    EXPECT_GT(tilt, kPi / 2);
    EXPECT_TRUE(flatlattice::withinTilt(p, tilt + 1e-6));
    EXPECT_FALSE(flatlattice::withinTilt(p, tilt - 1e-6));
    EXPECT_FALSE(flatlattice::withinTilt(p, kPi / 2));
}

TEST(FlightLimits, MisuseNamesTheArgument)
{
    const Primitive p2(FlatState{}, Vec3(1, 0, 0), 0.2, 2, 3);
    auto message = [](const std::function<void()> &f) { return flatlattice::test::invalidArgumentOf(f); };
    EXPECT_NE(message([&] { flatlattice::maxBodyRate(p2); }).find("order"), std::string::npos);
    EXPECT_NE(message([&] { flatlattice::withinBodyRate(p2, 1.0); }).find("order"), std::string::npos);
    const Primitive p3(FlatState{}, Vec3(1, 0, 0), 0.2, 3, 3);
    EXPECT_NE(message([&] { flatlattice::withinBodyRate(p3, -1.0); }).find("body_rate_max"), std::string::npos);
    EXPECT_NE(message([&] { flatlattice::withinTilt(p3, 0.0); }).find("tilt_max"), std::string::npos);
    EXPECT_NE(message([&] { flatlattice::withinTilt(p3, 4.0); }).find("tilt_max"), std::string::npos);
    EXPECT_NE(message([&] { flatlattice::withinThrust(p3, -1.0, 20.0); }).find("thrust_min"), std::string::npos);
    EXPECT_NE(message([&] { flatlattice::withinThrust(p3, 0.0, std::nan("")); }).find("thrust_max"), std::string::npos);
    EXPECT_NE(message([&] { flatlattice::withinThrust(p3, 12.0, 11.0); }).find("thrust_min"), std::string::npos);
    // hover: thrust g, level, no rate
    EXPECT_TRUE(flatlattice::withinThrust(p3, 0.0, std::numeric_limits<double>::infinity()));
}

namespace
{
    struct Planned
    {
        ob::PlannerStatus status;
        double maxTilt = 0.0;      // rad
        double maxThrust = 0.0;    // m/s^2
        double maxBodyRate = 0.0;  // rad/s, roll/pitch
    };

    /// Jerk control, no obstacles: from hover to a goal 6 m away; `configure` sets the limits.
    /// The trajectory is measured by dense sampling (kDt) through Flatness.
    Planned planWindowLike(const std::function<void(LatticePlanner &)> &configure)
    {
        // speed 10 m/s: room to hold the acceleration limit 10 m/s^2 (45 degrees) for a while
        auto space = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{10.0, 10.0, 60.0});
        space->setPositionBounds(Vec3(0, -3, 0), Vec3(8, 3, 3));
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([](const ob::State *) { return true; });
        si->setup();
        FlatState start, goal;
        start.p() = Vec3(1, 0, 1.5);
        goal.p() = Vec3(7, 0, 1.5);
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> s(space), g(space);
        space->setFlatState(s.get(), start);
        space->setFlatState(g.get(), goal);
        pdef->addStartState(s);
        pdef->setGoalState(g, 0.3);
        LatticePlanner planner(si);
        planner.setProblemDefinition(pdef);
        planner.setTau(0.2);
        planner.setUMax(50.0);
        planner.setUSamples(2);  // jerk steps of 25 m/s^3: a moves by 5 m/s^2 (27 degrees) per primitive
        planner.setRho(1000.0);  // time weighs most: the fastest plan accelerates at the limit
        planner.setMaxExpansions(200000);
        configure(planner);
        planner.setup();
        Planned out;
        out.status = planner.solve(ob::plannerNonTerminatingCondition());
        if (planner.getTrajectory())
            for (const Primitive &p : planner.getTrajectory()->primitives())
                for (double t = 0.0; t <= p.duration(); t += kDt)
                {
                    out.maxTilt = std::max(out.maxTilt, Flatness::tilt(p.derivative(2, t)));
                    out.maxThrust = std::max(out.maxThrust, thrustAt(p, t));
                    out.maxBodyRate = std::max(out.maxBodyRate, rateAt(p, t));
                }
        return out;
    }
}  // namespace

TEST(FlightLimits, PlannerKeepsTheTiltLimit)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const Planned free = planWindowLike([](LatticePlanner &) {});
    ASSERT_EQ(free.status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_GT(free.maxTilt * 180.0 / kPi, 30.0);
    const Planned limited = planWindowLike([](LatticePlanner &p) { p.setTiltMax(30.0); });
    ASSERT_EQ(limited.status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LE(limited.maxTilt * 180.0 / kPi, 30.0 + 1e-9);
}

TEST(FlightLimits, PlannerKeepsTheThrustAndBodyRateLimits)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const Planned free = planWindowLike([](LatticePlanner &) {});
    ASSERT_EQ(free.status, ob::PlannerStatus::EXACT_SOLUTION);
    const double thrustMax = 12.0, rateMax = 2.0;
    EXPECT_GT(free.maxThrust, thrustMax);
    EXPECT_GT(free.maxBodyRate, rateMax);
    const Planned thrust = planWindowLike([&](LatticePlanner &p) { p.setThrustMax(thrustMax); });
    ASSERT_EQ(thrust.status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LE(thrust.maxThrust, thrustMax * (1 + 1e-9));
    const Planned rate = planWindowLike([&](LatticePlanner &p) { p.setBodyRateMax(rateMax); });
    ASSERT_EQ(rate.status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LE(rate.maxBodyRate, rateMax * (1 + 1e-9));
}

namespace
{
    std::shared_ptr<ob::SpaceInformation> emptySpace(unsigned int order)
    {
        auto space = std::make_shared<FlatStateSpace>(3, order, FlatLimits{5.0, 10.0, 60.0});
        space->setPositionBounds(Vec3(0, -3, 0), Vec3(8, 3, 3));
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker([](const ob::State *) { return true; });
        si->setup();
        return si;
    }

    std::string setupMessage(LatticePlanner &planner)
    {
        try
        {
            planner.setup();
        }
        catch (const ompl::Exception &e)
        {
            return e.what();
        }
        return "no exception";
    }
}  // namespace

TEST(FlightLimits, PlannerParametersAndMisuse)
{
    auto si = emptySpace(2);
    LatticePlanner planner(si);
    // unset by default: thrust_min 0, the others infinite
    EXPECT_EQ(planner.getThrustMin(), 0.0);
    EXPECT_TRUE(std::isinf(planner.getThrustMax()));
    EXPECT_TRUE(std::isinf(planner.getTiltMax()));
    EXPECT_TRUE(std::isinf(planner.getBodyRateMax()));
    EXPECT_TRUE(planner.params().setParam("tilt_max", "45"));
    EXPECT_EQ(planner.getTiltMax(), 45.0);
    EXPECT_TRUE(planner.params().setParam("thrust_max", "20"));
    EXPECT_TRUE(planner.params().setParam("thrust_min", "2"));
    EXPECT_EQ(planner.getThrustMin(), 2.0);
    EXPECT_EQ(planner.getThrustMax(), 20.0);
    // infinity unsets a limit again, and the text reads back
    EXPECT_TRUE(planner.params().setParam("thrust_max", "inf"));
    EXPECT_TRUE(std::isinf(planner.getThrustMax()));
    EXPECT_EQ(planner.params().getParam("thrust_max")->getValue(), "inf");
    EXPECT_TRUE(planner.params().setParam("thrust_max", "20"));
    EXPECT_FALSE(planner.params().setParam("tilt_max", "wide"));
    EXPECT_FALSE(planner.params().setParam("tilt_max", "200"));
    EXPECT_EQ(planner.getTiltMax(), 45.0);
    EXPECT_THROW(planner.setTiltMax(0.0), ompl::Exception);
    EXPECT_THROW(planner.setTiltMax(181.0), ompl::Exception);
    EXPECT_THROW(planner.setThrustMin(-1.0), ompl::Exception);
    EXPECT_THROW(planner.setThrustMax(std::nan("")), ompl::Exception);
    EXPECT_THROW(planner.setBodyRateMax(0.0), ompl::Exception);
    // body rates need jerk: order 2 is refused at setup, naming the parameter
    planner.setBodyRateMax(3.0);
    EXPECT_NE(setupMessage(planner).find("body_rate_max"), std::string::npos);
    planner.setBodyRateMax(std::numeric_limits<double>::infinity());
    planner.setThrustMin(25.0);
    EXPECT_NE(setupMessage(planner).find("thrust_min"), std::string::npos);
}

TEST(FlightLimits, StartBeyondTheTiltIsInvalid)
{
    auto si = emptySpace(3);
    auto space = si->getStateSpace()->as<FlatStateSpace>();
    auto run = [&](const Vec3 &a, double tiltMaxDeg, double thrustMax)
    {
        FlatState start, goal;
        start.p() = Vec3(1, 0, 1.5);
        start.a() = a;
        goal.p() = Vec3(3, 0, 1.5);
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> s(si->getStateSpace()), g(si->getStateSpace());
        space->setFlatState(s.get(), start);
        space->setFlatState(g.get(), goal);
        pdef->addStartState(s);
        pdef->setGoalState(g, 0.3);
        LatticePlanner planner(si);
        planner.setProblemDefinition(pdef);
        planner.setUMax(50.0);
        planner.setMaxExpansions(20000);
        planner.setTiltMax(tiltMaxDeg);
        planner.setThrustMax(thrustMax);
        planner.setup();
        return planner.solve(ob::plannerNonTerminatingCondition());
    };
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    // a = (5, 0, 0): tilt atan(5 / 9.81) = 27 degrees, thrust 11.01
    EXPECT_EQ(run(Vec3(5, 0, 0), 20.0, 30.0), ob::PlannerStatus::INVALID_START);
    EXPECT_EQ(run(Vec3(5, 0, 0), 60.0, 11.0), ob::PlannerStatus::INVALID_START);
    EXPECT_NE(run(Vec3(5, 0, 0), 60.0, 30.0), ob::PlannerStatus::INVALID_START);
}

TEST(FlightLimits, ThroughFreeFallIsRefused)
{
    // n = a + g e3 = (-1, 0, -1) + (10, 0, 10) t vanishes at t = 0.1: the thrust flips direction
    FlatState s;
    s.a() = Vec3(-1.0, 0.0, -1.0 - flatlattice::kGravity);
    const Primitive p(s, Vec3(10.0, 0.0, 10.0), 0.2, 3, 3);
    EXPECT_LT(flatlattice::thrustRange(p).min, Flatness::kFreeFallThrust);
    EXPECT_EQ(flatlattice::maxTilt(p), kPi);
    EXPECT_TRUE(std::isinf(flatlattice::maxBodyRate(p)));
    EXPECT_FALSE(flatlattice::withinTilt(p, kPi * 0.999));
    EXPECT_FALSE(flatlattice::withinBodyRate(p, 1e6));
}

TEST(FlightLimits, TrajectoryExtremaAreThoseOfItsPrimitives)
{
    flatlattice::test::Random rng(12);
    for (unsigned int order = 2; order <= 4; ++order)
        for (int i = 0; i < 50; ++i)
        {
            const flatlattice::Trajectory t = flatlattice::test::randomTrajectory(rng, 3, order, 4, 0.3);
            const flatlattice::FlightExtrema e = flatlattice::flightExtrema(t);
            EXPECT_EQ(e.attitudeContinuous, order >= 3);
            double lo = std::numeric_limits<double>::infinity(), hi = 0.0, tilt = 0.0, rate = 0.0;
            for (const Primitive &p : t.primitives())
            {
                lo = std::min(lo, flatlattice::thrustRange(p).min);
                hi = std::max(hi, flatlattice::thrustRange(p).max);
                tilt = std::max(tilt, flatlattice::maxTilt(p));
                if (order >= 3)
                    rate = std::max(rate, flatlattice::maxBodyRate(p));
                // and no sample beyond them
                for (double s = 0.0; s <= p.duration(); s += 0.01)
                {
                    EXPECT_GE(thrustAt(p, s), e.minThrust * (1 - 1e-12));
                    EXPECT_LE(thrustAt(p, s), e.maxThrust * (1 + 1e-12));
                    EXPECT_LE(tiltAt(p, s), e.maxTilt * (1 + 1e-12));
                }
            }
            EXPECT_EQ(e.minThrust, lo);
            EXPECT_EQ(e.maxThrust, hi);
            EXPECT_EQ(e.maxTilt, tilt);
            EXPECT_EQ(e.maxBodyRate, rate);
        }
    // empty: the start state (hover below jerk control, whose states hold no acceleration)
    FlatState start;
    start.a() = Vec3(3.0, 0.0, 0.0);
    const flatlattice::FlightExtrema jerk = flatlattice::flightExtrema(flatlattice::Trajectory(3, 3, start));
    EXPECT_DOUBLE_EQ(jerk.maxThrust, std::hypot(3.0, flatlattice::kGravity));
    EXPECT_DOUBLE_EQ(jerk.maxTilt, std::atan2(3.0, flatlattice::kGravity));
    const flatlattice::FlightExtrema acc = flatlattice::flightExtrema(flatlattice::Trajectory(3, 2, FlatState{}));
    EXPECT_DOUBLE_EQ(acc.minThrust, flatlattice::kGravity);
    EXPECT_EQ(acc.maxTilt, 0.0);
}

// Oracle: dense sampling, as for v/a/j (Primitive.ExtremaAgreeWithDenseSampling): on 100,000
// random primitives per order, the exact thrust range, tilt and body rate are never beaten by a
// sample (thrust, tilt and |j - (j . z_B) z_B| / f recomputed from the sampled derivatives). So a
// check against them never passes a sampled violation; ExactExtremaMatchDenseSampling shows they
// are tight.
TEST(FlightLimits, NoSampleBeyondTheExactExtremaOnAHundredThousandPrimitivesPerOrder)
{
    flatlattice::test::Random rnd(flatlattice::test::kSeed + 2);
    constexpr int kPrimitivesPerOrder = 100000;
    constexpr int kSamples = 64;
    for (unsigned int order = 2; order <= 4; ++order)
    {
        int failures = 0, nearFreeFall = 0;
        for (int trial = 0; trial < kPrimitivesPerOrder && failures < 5; ++trial)
        {
            FlatState s;
            s.v() = rnd.vector(5.0, 3);
            if (order >= 3)
                s.a() = Vec3(rnd.uniform(-12, 12), rnd.uniform(-12, 12), rnd.uniform(-25, 12));
            if (order >= 4)
                s.j() = rnd.vector(40.0, 3);
            const double scale = order == 2 ? 15.0 : order == 3 ? 60.0 : 300.0;
            Vec3 u = rnd.vector(scale, 3);
            if (order == 2)
                u.z() = rnd.uniform(-25, 12);
            const Primitive p(s, u, rnd.uniform(0.05, 0.4), order, 3);
            double fmin = std::numeric_limits<double>::infinity(), fmax = 0.0, tilt = 0.0, rate = 0.0;
            for (int k = 0; k <= kSamples; ++k)
            {
                const double t = p.duration() * k / kSamples;
                const Vec3 n = p.derivative(2, t) + Vec3(0.0, 0.0, flatlattice::kGravity);
                const double f = n.norm();
                fmin = std::min(fmin, f);
                fmax = std::max(fmax, f);
                tilt = std::max(tilt, std::atan2(n.head<2>().norm(), n.z()));
                if (order >= 3 && f > 0.0)
                {
                    const Vec3 z = n / f, j = p.derivative(3, t);
                    rate = std::max(rate, (j - z * z.dot(j)).norm() / f);
                }
            }
            nearFreeFall += fmin < 0.5;
            const flatlattice::ThrustRange range = flatlattice::thrustRange(p);
            const double exactTilt = flatlattice::maxTilt(p);
            auto tol = [](double x) { return 1e-9 * (1.0 + std::abs(x)); };
            bool ok = range.min <= fmin + tol(fmin) && range.max >= fmax - tol(fmax) && exactTilt >= tilt - tol(tilt);
            if (order >= 3)
                ok = ok && flatlattice::maxBodyRate(p) >= rate - tol(rate);
            if (!ok)
            {
                ++failures;
                ADD_FAILURE() << "order " << order << " trial " << trial << ": thrust [" << range.min << ", "
                              << range.max << "] against sampled [" << fmin << ", " << fmax << "], tilt " << exactTilt
                              << " against " << tilt;
            }
        }
        EXPECT_LT(nearFreeFall, kPrimitivesPerOrder / 4) << "order " << order;  // (most are ordinary flight)
    }
}

TEST(FlightLimits, TheHeadingCheckNeverPassesAViolation)
{
    // Oracle: 2,000 instants of each primitive. withinHeading is certified, not exact: every
    // primitive it passes keeps the heading within the half angle wherever the horizontal speed
    // exceeds the threshold; and it passes most of those that keep a margin of 10 % of the half
    // angle at their constrained instants (it is not a check that refuses everything).
    flatlattice::test::Random rng(4242);
    for (unsigned int order = 1; order <= 4; ++order)
    {
        int passed = 0, violating = 0, clear = 0, clearPassed = 0;
        for (int i = 0; i < 6000; ++i)
        {
            const Primitive q = flatlattice::test::randomPrimitive(rng, order);
            FlatState start = q.start();
            // half the primitives start with the heading along the velocity, turning with it
            const Vec3 v0 = q.derivative(1, 0.0), v1 = q.derivative(1, q.duration());
            const bool along = i % 2 == 0;
            start.yaw = along ? std::atan2(v0.y(), v0.x()) + rng.uniform(-0.2, 0.2) : rng.uniform(-kPi, kPi);
            const double turn = flatlattice::wrapAngle(std::atan2(v1.y(), v1.x()) - std::atan2(v0.y(), v0.x()));
            const double yawRate = along ? turn / q.duration() + rng.uniform(-0.3, 0.3) : rng.uniform(-3.0, 3.0);
            const Primitive p(start, q.input(), q.duration(), order, 3, yawRate);
            const double halfAngle = rng.uniform(0.2, 1.6), minSpeed = rng.uniform(0.2, 1.5);
            double worst = 0.0;  // the largest angle at a constrained instant
            bool constrained = false;
            for (int k = 0; k <= 2000; ++k)
            {
                const double t = p.duration() * k / 2000.0;
                const Vec3 v = p.derivative(1, t);
                if (std::hypot(v.x(), v.y()) <= minSpeed)
                    continue;
                constrained = true;
                const double yaw = p.yaw(t);
                const double angle = std::atan2(std::abs(std::cos(yaw) * v.y() - std::sin(yaw) * v.x()),
                                                std::cos(yaw) * v.x() + std::sin(yaw) * v.y());
                worst = std::max(worst, angle);
            }
            const bool ok = flatlattice::withinHeading(p, halfAngle, minSpeed);
            passed += ok ? 1 : 0;
            if (worst > halfAngle * (1.0 + 1e-9))
            {
                ++violating;
                EXPECT_FALSE(ok) << "order " << order << " primitive " << i << ": " << worst << " > " << halfAngle;
            }
            else if (constrained && worst < 0.9 * halfAngle)
            {
                ++clear;
                clearPassed += ok ? 1 : 0;
            }
        }
        std::printf("order %u: %d violating, %d constrained and clear of which %d passed, %d passed in all\n", order,
                    violating, clear, clearPassed, passed);
        EXPECT_GT(violating, 1000) << order;
        EXPECT_GT(clear, 300) << order;
        EXPECT_GT(clearPassed, 0.8 * clear) << order;
    }
    EXPECT_THROW((void)flatlattice::withinHeading(flatlattice::test::randomPrimitive(rng, 2), 0.0, 1.0),
                 std::invalid_argument);
    EXPECT_THROW((void)flatlattice::withinHeading(flatlattice::test::randomPrimitive(rng, 2), 4.0, 1.0),
                 std::invalid_argument);
    EXPECT_THROW((void)flatlattice::withinHeading(flatlattice::test::randomPrimitive(rng, 2), 1.0, -1.0),
                 std::invalid_argument);
    EXPECT_THROW((void)flatlattice::withinHeading(flatlattice::test::randomPrimitive(rng, 2), 1.0, 0.0),
                 std::invalid_argument);
    // from rest along the heading: certified at thresholds of 0.05 and 0.5 m/s (the intervals near
    // the standstill stay below them)
    for (unsigned int order = 2; order <= 3; ++order)
        for (const double minSpeed : {0.05, 0.5})
        {
            const Primitive fromRest(FlatState{}, Vec3(order == 2 ? 2.0 : 10.0, 0, 0), 0.3, order, 3);
            EXPECT_TRUE(flatlattice::withinHeading(fromRest, 0.2, minSpeed)) << order << " " << minSpeed;
        }
    EXPECT_THROW((void)flatlattice::withinHeading(flatlattice::test::randomPrimitive(rng, 2), 1.0, std::nan("")),
                 std::invalid_argument);
}
