#include "flatlattice/core/Flatness.h"
#include "flatlattice/io/TrajectoryIO.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using flatlattice::FlatState;
using flatlattice::Primitive;
using flatlattice::Trajectory;
using flatlattice::Vec3;
using flatlattice::test::randomTrajectory;

TEST(TrajectoryIO, JsonRoundTripIsExact)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 4; ++order)
        for (unsigned int dim = 2; dim <= 3; ++dim)
        {
            const Trajectory traj = randomTrajectory(rng, dim, order, 7);
            std::stringstream ss;
            flatlattice::writeTrajectoryJson(ss, traj);
            const Trajectory back = flatlattice::readTrajectoryJson(ss);
            ASSERT_EQ(back.size(), traj.size());
            EXPECT_EQ(back.dim(), dim);
            EXPECT_EQ(back.order(), order);
            EXPECT_TRUE(back.start().equalTo(traj.start(), order));
            for (std::size_t i = 0; i < traj.size(); ++i)
            {
                EXPECT_TRUE(back.primitives()[i].start().equalTo(traj.primitives()[i].start(), order));
                EXPECT_EQ(back.primitives()[i].input(), traj.primitives()[i].input());
                EXPECT_EQ(back.primitives()[i].duration(), traj.primitives()[i].duration());
            }
            EXPECT_EQ(flatlattice::trajectoryToJson(back), flatlattice::trajectoryToJson(traj));
        }
    // an empty trajectory round-trips too
    const Trajectory empty(3, 3, FlatState{});
    EXPECT_TRUE(flatlattice::trajectoryFromJson(flatlattice::trajectoryToJson(empty)).empty());
}

TEST(TrajectoryIO, JsonReaderNamesWhatIsWrong)
{
    Trajectory traj(2, 2, FlatState{});
    traj.append(Vec3(1.0, 0.0, 0.0), 0.5);
    traj.append(Vec3(0.0, 1.0, 0.0), 0.5);
    const std::string good = flatlattice::trajectoryToJson(traj);
    auto expectError = [](const std::string &text, const std::string &needle)
    {
        try
        {
            flatlattice::trajectoryFromJson(text);
            ADD_FAILURE() << "accepted: " << text;
        }
        catch (const std::runtime_error &e)
        {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    auto replace = [&](const std::string &from, const std::string &to)
    {
        std::string s = good;
        const auto pos = s.find(from);
        EXPECT_NE(pos, std::string::npos) << from;
        return s.replace(pos, from.size(), to);
    };
    expectError("", "malformed");
    expectError(good.substr(0, good.size() / 2), "malformed");
    expectError("[1, 2]", "top level must be an object");
    expectError(replace("\"dim\": 2", "\"dim\": 4"), "\"dim\" must be 2 or 3");
    expectError(replace("\"order\": 2", "\"order\": \"two\""), "\"order\" must be an integer");
    expectError(replace("\"version\": 1", "\"version\": 1, \"colour\": 3"), "unknown key \"colour\"");
    expectError(replace("\"duration\": 0.5", "\"duration\": -0.5"), "duration must be > 0");
    expectError(replace("\"duration\": 0.5", "\"duration\": 1e999"), "malformed");
    expectError(replace("\"format\": \"flatlattice-trajectory\"", "\"format\": \"other\""), "\"format\"");
    expectError(replace("\"input\": [\n    0.0,", "\"input\": [\n    0.0, 1.0,"), "input must be an array of 2");
    expectError(replace("\"input\": [\n    1.0,", "\"inputs\": [\n    1.0,"), "unknown key \"inputs\"");
    // the second primitive (which starts at x = 0.125) no longer starts where the first ends
    expectError(replace("0.125", "0.25"), "does not start where");
}

namespace
{
    constexpr const char *kCsvHeader = "t,px,py,pz,vx,vy,vz,ax,ay,az,jx,jy,jz,roll,pitch,yaw,thrust,wx,wy,wz,tilt_deg";
    constexpr int kCsvColumns = 21;

    /// The rows of writeTrajectoryCsv's output, each as its numbers; the header is checked against kCsvHeader.
    std::vector<std::vector<double>> csvRows(const Trajectory &traj, double dt, double yaw = 0.0)
    {
        std::stringstream ss;
        flatlattice::writeTrajectoryCsv(ss, traj, dt, yaw);
        std::string line;
        std::getline(ss, line);
        EXPECT_EQ(line, kCsvHeader);
        EXPECT_STREQ(flatlattice::kTrajectoryCsvHeader, kCsvHeader);
        std::vector<std::vector<double>> rows;
        while (std::getline(ss, line))
        {
            std::vector<double> row;
            std::stringstream fields(line);
            std::string field;
            while (std::getline(fields, field, ','))
                row.push_back(std::stod(field));
            EXPECT_EQ(row.size(), static_cast<std::size_t>(kCsvColumns)) << line;
            rows.push_back(row);
        }
        return rows;
    }

    /// Body rates by finite differences of the attitude: vee(R(t)^T (R(t+h) - R(t-h)) / 2h), with R
    /// from Flatness::rotation at the trajectory's acceleration (yaw held).
    Vec3 finiteDifferenceRates(const Trajectory &traj, double t, double h, double yaw)
    {
        auto R = [&](double s) { return flatlattice::Flatness::rotation(traj.evaluate(s).a(), yaw); };
        const Eigen::Matrix3d W = R(t).transpose() * (R(t + h) - R(t - h)) / (2.0 * h);
        return Vec3(W(2, 1), W(0, 2), W(1, 0));
    }
}  // namespace

TEST(TrajectoryIO, CsvHasTheDocumentedColumns)
{
    flatlattice::test::Random rng;
    const Trajectory traj = randomTrajectory(rng, 3, 3, 4, 0.25);
    const auto rows = csvRows(traj, 0.01);
    EXPECT_EQ(rows.size(), 101u);  // t = 0, 0.01, ..., 1.0
    std::stringstream ss;
    EXPECT_THROW(flatlattice::writeTrajectoryCsv(ss, traj, 0.0), std::invalid_argument);
}

// Oracle: finite differences of the attitude along random jerk and snap trajectories; the tilt
// against the angle of the thrust from the vertical.
TEST(TrajectoryIO, CsvBodyRatesMatchFiniteDifferencesOfTheAttitude)
{
    flatlattice::test::Random rng;
    constexpr double h = 1e-6;
    int compared = 0;
    double largest = 0.0;
    for (unsigned int order = 3; order <= 4; ++order)
        for (int trial = 0; trial < 20; ++trial)
        {
            Trajectory traj(3, order, rng.state(order, 3, 2.0));
            for (int i = 0; i < 5; ++i)
                traj.append(rng.vector(order == 3 ? 30.0 : 100.0, 3), rng.uniform(0.1, 0.4));
            const double yaw = rng.uniform(-3.0, 3.0);
            const auto rows = csvRows(traj, 0.013, yaw);
            ASSERT_GE(rows.size(), 2u);
            for (std::size_t r = 0; r + 1 < rows.size(); ++r)
            {
                const auto &row = rows[r];
                const double t = row[0];
                // the derivatives are columns 1..12 of the state at t
                const FlatState s = traj.evaluate(t);
                for (unsigned int m = 0; m < 4; ++m)
                    for (int i = 0; i < 3; ++i)
                        EXPECT_EQ(row[1 + 3 * m + static_cast<unsigned int>(i)], s.d[m][i]);
                const Vec3 n = s.a() + Vec3(0.0, 0.0, flatlattice::kGravity);
                EXPECT_NEAR(row[20], std::atan2(n.head<2>().norm(), n.z()) * 180.0 / M_PI, 1e-9);
                // skip instants within h of a junction, where the jerk jumps (order 3)
                bool nearJunction = false;
                for (std::size_t i = 0; i <= traj.size(); ++i)
                    nearJunction = nearJunction || std::abs(t - traj.startTime(i)) < 2.0 * h;
                if (nearJunction)
                    continue;
                const Vec3 fd = finiteDifferenceRates(traj, t, h, yaw);
                const Vec3 w(row[17], row[18], row[19]);
                EXPECT_LT((w - fd).norm(), 1e-5 * (1.0 + fd.norm())) << "order " << order << " t " << t;
                largest = std::max(largest, fd.norm());
                ++compared;
            }
        }
    EXPECT_GT(compared, 1000);
    EXPECT_GT(largest, 1.0);  // the rates compared are not all near zero
}

// The last row is the end state: the input stops there, so derivatives of the order and above
// are zero (a trajectory that comes to rest ends with zero body rates, not the last input's).
TEST(TrajectoryIO, CsvLastRowIsTheEndState)
{
    // bang-bang jerk from rest to rest: the last primitive's jerk is +40, the end state's none
    const double jerk = 40.0, tau = 0.2;
    FlatState rest;
    rest.p() = Vec3(0.0, 0.0, 1.0);
    Trajectory traj(3, 3, rest);
    traj.append(Vec3(jerk, 0.0, 0.0), tau);
    traj.append(Vec3(-jerk, 0.0, 0.0), 2.0 * tau);
    traj.append(Vec3(jerk, 0.0, 0.0), tau);
    ASSERT_LT(traj.end().v().norm(), 1e-12);
    ASSERT_LT(traj.end().a().norm(), 1e-12);
    const auto rows = csvRows(traj, 0.01);
    const auto &last = rows.back();
    EXPECT_DOUBLE_EQ(last[0], traj.duration());
    for (unsigned int m = 0; m < 3; ++m)
        for (int i = 0; i < 3; ++i)
            EXPECT_EQ(last[1 + 3 * m + static_cast<unsigned int>(i)], traj.end().d[m][i]);
    for (int c = 10; c <= 12; ++c)
        EXPECT_EQ(last[static_cast<std::size_t>(c)], 0.0) << "jerk column " << c;
    for (int c = 17; c <= 19; ++c)
        EXPECT_LT(std::abs(last[static_cast<std::size_t>(c)]), 1e-9) << "body rate column " << c;
    EXPECT_LT(last[20], 1e-9);
    // the row before still flies the last input: pitching at a rate the jerk gives
    const auto &before = rows[rows.size() - 2];
    EXPECT_EQ(before[10], jerk);
    EXPECT_GT(std::abs(before[18]), 1.0);

    // snap control: the end state holds its jerk, and the last row's rates are its limit
    flatlattice::test::Random rng;
    Trajectory snap(3, 4, rng.state(4, 3, 2.0));
    for (int i = 0; i < 3; ++i)
        snap.append(rng.vector(50.0, 3), 0.3);
    const auto snapRows = csvRows(snap, 0.01);
    const auto &end = snapRows.back();
    for (unsigned int m = 0; m < 4; ++m)
        for (int i = 0; i < 3; ++i)
            EXPECT_EQ(end[1 + 3 * m + static_cast<unsigned int>(i)], snap.end().d[m][i]);
    const auto att = flatlattice::Flatness::attitude(snap.end().a(), snap.end().j());
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(end[17 + static_cast<std::size_t>(i)], att.bodyRates[i]);
}

// Below jerk control the jerk is not defined (the acceleration jumps at the junctions): the rates
// are written as zero, the attitude still follows the acceleration.
TEST(TrajectoryIO, CsvBodyRatesAreZeroBelowJerkControl)
{
    flatlattice::test::Random rng;
    for (unsigned int order = 1; order <= 2; ++order)
    {
        const Trajectory traj = randomTrajectory(rng, 3, order, 5, 0.3);
        const auto rows = csvRows(traj, 0.02);
        double tilt = 0.0;
        for (const auto &row : rows)
        {
            for (int c = 17; c <= 19; ++c)
                EXPECT_EQ(row[static_cast<std::size_t>(c)], 0.0) << "order " << order;
            tilt = std::max(tilt, row[20]);
        }
        if (order == 2)
        {
            EXPECT_GT(tilt, 1.0);  // the acceleration tilts the thrust
        }
    }
}

// A planned yaw: the JSON holds it bit for bit; the CSV's yaw is the planned one and its body
// rates, through the yaw rate too, match finite differences of the attitude with that yaw.
TEST(TrajectoryIO, APlannedYawIsWrittenReadBackAndTurnsTheAttitude)
{
    flatlattice::test::Random rng(77);
    constexpr double h = 1e-6;
    int compared = 0;
    for (int trial = 0; trial < 12; ++trial)
    {
        FlatState start = rng.state(3, 3, 2.0);
        start.yaw = rng.uniform(-3.0, 3.0);
        Trajectory traj(3, 3, start);
        for (int i = 0; i < 5; ++i)
            traj.append(rng.vector(30.0, 3), rng.uniform(0.1, 0.4), rng.uniform(-2.0, 2.0));
        const Trajectory back = flatlattice::trajectoryFromJson(flatlattice::trajectoryToJson(traj));
        ASSERT_EQ(back.size(), traj.size());
        EXPECT_EQ(back.start().yaw, traj.start().yaw);
        for (std::size_t i = 0; i < traj.size(); ++i)
        {
            EXPECT_EQ(back.primitives()[i].yawRate(), traj.primitives()[i].yawRate());
            EXPECT_EQ(back.primitives()[i].start().yaw, traj.primitives()[i].start().yaw);
        }
        EXPECT_EQ(back.end().yaw, traj.end().yaw);
        const auto rows = csvRows(traj, 0.013);
        for (std::size_t r = 0; r + 1 < rows.size(); ++r)
        {
            const double t = rows[r][0];
            // (the Euler yaw of a frame tilted beyond 90 degrees is the heading's opposite)
            if (rows[r][20] < 90.0)
            {
                EXPECT_NEAR(std::remainder(rows[r][15] - traj.evaluate(t).yaw, 2.0 * M_PI), 0.0, 1e-9) << t;
            }
            bool nearJunction = false;
            for (std::size_t i = 0; i <= traj.size(); ++i)
                nearJunction = nearJunction || std::abs(t - traj.startTime(i)) < 2.0 * h;
            if (nearJunction)
                continue;
            auto R = [&](double s)
            {
                const FlatState x = traj.evaluate(s);
                return flatlattice::Flatness::rotation(x.a(), x.yaw);
            };
            const Eigen::Matrix3d W = R(t).transpose() * (R(t + h) - R(t - h)) / (2.0 * h);
            const Vec3 fd(W(2, 1), W(0, 2), W(1, 0));
            const Vec3 w(rows[r][17], rows[r][18], rows[r][19]);
            EXPECT_LT((w - fd).norm(), 1e-5 * (1.0 + fd.norm())) << "t " << t;
            ++compared;
        }
    }
    EXPECT_GT(compared, 500);
    // a trajectory that holds yaw 0 writes no yaw keys (its files are those without yaw)
    flatlattice::test::Random plain(5);
    EXPECT_EQ(flatlattice::trajectoryToJson(randomTrajectory(plain, 3, 3, 3)).find("yaw"), std::string::npos);
    // a yaw rate that is not a number is refused by name
    Trajectory one(3, 1, FlatState{});
    one.append(Vec3(1, 0, 0), 0.5, 1.0);
    std::string text = flatlattice::trajectoryToJson(one);
    const std::size_t at = text.find("\"yaw_rate\": 1.0");
    ASSERT_NE(at, std::string::npos) << text;
    text.replace(at, std::string("\"yaw_rate\": 1.0").size(), "\"yaw_rate\": \"fast\"");
    try
    {
        (void)flatlattice::trajectoryFromJson(text);
        ADD_FAILURE() << "a text yaw rate was read";
    }
    catch (const std::runtime_error &e)
    {
        EXPECT_NE(std::string(e.what()).find("primitive 0 yaw_rate must be a number"), std::string::npos) << e.what();
    }
}
