#include "planner/GoalShot.h"

#include "flatlattice/core/Trajectory.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

using flatlattice::FlatState;
using flatlattice::Trajectory;
using flatlattice::Vec3;
using flatlattice::detail::GoalShots;
using flatlattice::detail::kShotTarget;
using flatlattice::detail::Shot;
using flatlattice::detail::ShotGoal;

namespace
{
    /// A random goal for order k in dim dimensions: a ball or a box, some with the end velocity
    /// and acceleration fixed.
    ShotGoal randomGoal(flatlattice::test::Random &rng, unsigned int order, unsigned int dim)
    {
        ShotGoal goal;
        goal.order = order;
        goal.dim = dim;
        goal.tau = rng.uniform(0.1, 0.6);
        goal.rho = rng.uniform(0.0, 50.0);
        goal.uMax = Vec3::Constant(1e9);
        goal.position = rng.vector(3.0, dim);
        goal.radius = rng.uniform(0.05, 0.8);
        goal.perAxis = rng.integer(0, 1) == 1;
        goal.fixVelocity = order >= 2 && rng.integer(0, 2) == 0;
        goal.fixAcceleration = order >= 3 && rng.integer(0, 2) == 0;
        goal.velocity = rng.vector(1.0, dim);
        goal.acceleration = rng.vector(1.0, dim);
        goal.maxPieces = static_cast<unsigned int>(rng.integer(1, 16));
        return goal;
    }

    Trajectory flown(const FlatState &s, const ShotGoal &goal, const Shot &shot)
    {
        Trajectory t(goal.dim, goal.order, s);
        for (const Vec3 &u : shot.inputs)
            t.append(u, goal.tau, shot.yawRate);
        return t;
    }

    /// The matrix that maps the pieces' inputs along one axis to the end's derivatives 0..k-1 from
    /// rest, column by column from a unit input in each piece, flown by Trajectory (the oracle
    /// knows nothing of GoalShots' closed form).
    Eigen::MatrixXd endMap(const ShotGoal &goal, unsigned int pieces)
    {
        Eigen::MatrixXd m(goal.order, pieces);
        for (unsigned int i = 0; i < pieces; ++i)
        {
            Trajectory t(1 + 1, goal.order, FlatState{});  // (planar: the x axis)
            for (unsigned int j = 0; j < pieces; ++j)
                t.append(Vec3(j == i ? 1.0 : 0.0, 0.0, 0.0), goal.tau);
            for (unsigned int d = 0; d < goal.order; ++d)
                m(d, i) = t.end().d[d].x();
        }
        return m;
    }
}  // namespace

// Every shot flown by Trajectory ends in its goal: the position within kShotTarget of the
// threshold (ball or box), the velocity and acceleration at theirs where fixed; its cost is the
// flown trajectory's; shots come cheapest first, each of a different length.
TEST(GoalShots, EveryShotEndsInItsGoalAtItsCost)
{
    flatlattice::test::Random rng(5);
    int checked = 0, bounded = 0;
    for (int trial = 0; trial < 2000; ++trial)
    {
        const unsigned int order = 1 + static_cast<unsigned int>(trial % 4);
        const unsigned int dim = 2 + static_cast<unsigned int>((trial / 4) % 2);
        const ShotGoal goal = randomGoal(rng, order, dim);
        const FlatState s = rng.state(order, dim, 2.0);
        const GoalShots shots(goal);
        const std::vector<Shot> found = shots.from(s, 100);
        // a cost bound leaves out exactly the shots that cost as much or more
        if (found.size() >= 2)
        {
            const std::vector<Shot> cheaper = shots.from(s, 100, 0.0, 0.0, found[1].cost);
            const auto expected = static_cast<std::size_t>(
                std::count_if(found.begin(), found.end(), [&](const Shot &x) { return x.cost < found[1].cost; }));
            ASSERT_EQ(cheaper.size(), expected) << "trial " << trial;
            EXPECT_EQ(cheaper.front().cost, found.front().cost);
            ++bounded;
        }
        for (std::size_t i = 0; i < found.size(); ++i)
        {
            ++checked;
            const Shot &shot = found[i];
            ASSERT_FALSE(shot.inputs.empty());
            ASSERT_LE(shot.inputs.size(), goal.maxPieces);
            if (i > 0)
            {
                EXPECT_GE(shot.cost, found[i - 1].cost);
                EXPECT_NE(shot.inputs.size(), found[i - 1].inputs.size());
            }
            const Trajectory t = flown(s, goal, shot);
            EXPECT_NEAR(t.cost(goal.rho), shot.cost, 1e-9 * (1.0 + shot.cost)) << "trial " << trial;
            const FlatState end = t.end();
            const Vec3 off = end.p() - goal.position;
            const double reach = kShotTarget * goal.radius + 1e-9 * (1.0 + goal.position.norm());
            if (goal.perAxis)
            {
                EXPECT_LE(off.head(dim).cwiseAbs().maxCoeff(), reach) << "trial " << trial;
            }
            else
            {
                EXPECT_LE(off.head(dim).norm(), reach) << "trial " << trial;
            }
            if (goal.fixVelocity)
            {
                EXPECT_LE((end.v() - goal.velocity).head(dim).norm(), 1e-8) << "trial " << trial;
            }
            if (goal.fixAcceleration)
            {
                EXPECT_LE((end.a() - goal.acceleration).head(dim).norm(), 1e-8) << "trial " << trial;
            }
        }
    }
    EXPECT_GT(checked, 5000);
    EXPECT_GT(bounded, 500);
}

// Each shot's input is the least-effort one for its length: Eigen's minimum-norm solution of the
// end-state equations (position, and velocity and acceleration where fixed), built by flying unit
// inputs (endMap), costs the same for the shot's end; and where the position alone is asked for,
// no other point of the goal's ball or box reached in as many pieces (random ones, and the
// centre) costs less.
TEST(GoalShots, EachShotIsTheLeastEffortForItsLength)
{
    flatlattice::test::Random rng(6);
    int compared = 0;
    for (int trial = 0; trial < 600; ++trial)
    {
        const unsigned int order = 1 + static_cast<unsigned int>(trial % 4);
        const unsigned int dim = 2 + static_cast<unsigned int>((trial / 4) % 2);
        const ShotGoal goal = randomGoal(rng, order, dim);
        const bool positionOnly = !goal.fixVelocity && !goal.fixAcceleration;
        const FlatState s = rng.state(order, dim, 2.0);
        for (const Shot &shot : GoalShots(goal).from(s, 100))
        {
            const unsigned int n = static_cast<unsigned int>(shot.inputs.size());
            // the end's rows: position, then the fixed velocity and acceleration
            std::vector<unsigned int> rows{0};
            if (goal.fixVelocity)
                rows.push_back(1);
            if (goal.fixAcceleration)
                rows.push_back(2);
            const Eigen::MatrixXd map = endMap(goal, n);
            Eigen::MatrixXd equations(rows.size(), n);
            for (std::size_t r = 0; r < rows.size(); ++r)
                equations.row(static_cast<Eigen::Index>(r)) = map.row(rows[r]);
            // the drift from s with no input, flown
            Trajectory coast(dim, order, s);
            for (unsigned int i = 0; i < n; ++i)
                coast.append(Vec3::Zero(), goal.tau);
            const FlatState drift = coast.end();
            const Vec3 target = flown(s, goal, shot).end().p();
            auto effortTo = [&](const Vec3 &q)
            {
                double effort = 0.0;
                for (unsigned int a = 0; a < dim; ++a)
                {
                    Eigen::VectorXd b(rows.size());
                    for (std::size_t r = 0; r < rows.size(); ++r)
                    {
                        const double want =
                            rows[r] == 0 ? q[a] : (rows[r] == 1 ? goal.velocity[a] : goal.acceleration[a]);
                        b[static_cast<Eigen::Index>(r)] = want - drift.d[rows[r]][a];
                    }
                    const Eigen::VectorXd u = equations.completeOrthogonalDecomposition().solve(b);
                    effort += goal.tau * u.squaredNorm();
                }
                return effort;
            };
            const double effort = shot.cost - goal.rho * n * goal.tau;
            EXPECT_NEAR(effortTo(target), effort, 1e-7 * (1.0 + effort)) << "trial " << trial;
            // other points of the shrunk goal: never cheaper
            for (int k = 0; positionOnly && k < 20; ++k)
            {
                Vec3 q = goal.position;
                if (k > 0)
                {
                    Vec3 d = rng.vector(1.0, dim);
                    if (!goal.perAxis)
                        d *= 1.0 / std::max(1.0, d.norm());
                    q += kShotTarget * goal.radius * d;
                }
                if (dim == 2)
                    q.z() = s.p().z();
                EXPECT_GE(effortTo(q), effort * (1 - 1e-9) - 1e-12) << "trial " << trial;
            }
            ++compared;
        }
    }
    EXPECT_GT(compared, 1000);
}

// With a yaw turn, each shot turns the yaw by it at one rate within the yaw-rate bound, its effort
// in the cost (the flown trajectory's), lengths too short for the bound left out; the shots of
// `count` are the first of the longer list; without a turn the rate is 0.
TEST(GoalShots, ShotsTurnTheYawWithinItsRateAndCountItsEffort)
{
    flatlattice::test::Random rng(8);
    int turned = 0, shortLeftOut = 0;
    for (int trial = 0; trial < 1000; ++trial)
    {
        const unsigned int order = 1 + static_cast<unsigned int>(trial % 4);
        const unsigned int dim = 2 + static_cast<unsigned int>((trial / 4) % 2);
        const ShotGoal goal = randomGoal(rng, order, dim);
        FlatState s = rng.state(order, dim, 2.0);
        s.yaw = rng.uniform(-3.0, 3.0);
        const double turn = rng.uniform(-3.1, 3.1), rateMax = rng.uniform(0.3, 3.0);
        const GoalShots shots(goal);
        const std::vector<Shot> all = shots.from(s, 100, turn, rateMax);
        const std::vector<Shot> two = shots.from(s, 2, turn, rateMax);
        ASSERT_EQ(two.size(), std::min<std::size_t>(2, all.size()));
        for (std::size_t i = 0; i < two.size(); ++i)
        {
            EXPECT_EQ(two[i].inputs.size(), all[i].inputs.size());
            EXPECT_EQ(two[i].cost, all[i].cost);
        }
        for (const Shot &shot : all)
        {
            const double T = static_cast<double>(shot.inputs.size()) * goal.tau;
            EXPECT_NEAR(shot.yawRate * T, turn, 1e-12);
            EXPECT_LE(std::abs(shot.yawRate), rateMax * (1 + 1e-12));
            const Trajectory t = flown(s, goal, shot);
            EXPECT_NEAR(t.cost(goal.rho), shot.cost, 1e-9 * (1.0 + shot.cost)) << "trial " << trial;
            EXPECT_NEAR(t.end().yaw, s.yaw + turn, 1e-12);
            ++turned;
        }
        // a length of one piece turns by at most rateMax tau: shorter shots are left out
        if (std::abs(turn) > rateMax * goal.tau)
        {
            for (const Shot &shot : all)
                EXPECT_GE(static_cast<double>(shot.inputs.size()) * goal.tau * rateMax, std::abs(turn) * (1 - 1e-12));
            shortLeftOut += static_cast<int>(shots.from(s, 100).size() > all.size());
        }
        for (const Shot &shot : shots.from(s, 100))
            EXPECT_EQ(shot.yawRate, 0.0);
    }
    EXPECT_GT(turned, 2000);
    EXPECT_GT(shortLeftOut, 100);
}

// A shot never holds an input beyond uMax on an axis, and shots of every length are left out when
// the bound is below what each needs.
TEST(GoalShots, InputsStayWithinTheirBound)
{
    flatlattice::test::Random rng(7);
    int kept = 0, dropped = 0;
    for (int trial = 0; trial < 1000; ++trial)
    {
        const unsigned int order = 1 + static_cast<unsigned int>(trial % 4);
        const unsigned int dim = 2 + static_cast<unsigned int>((trial / 4) % 2);
        ShotGoal goal = randomGoal(rng, order, dim);
        const FlatState s = rng.state(order, dim, 2.0);
        const std::size_t unbounded = GoalShots(goal).from(s, 100).size();
        goal.uMax = Vec3(rng.uniform(0.2, 5.0), rng.uniform(0.2, 5.0), rng.uniform(0.2, 5.0));
        const std::vector<Shot> bounded = GoalShots(goal).from(s, 100);
        for (const Shot &shot : bounded)
            for (const Vec3 &u : shot.inputs)
                for (unsigned int a = 0; a < 3; ++a)
                    EXPECT_LE(std::abs(u[a]), goal.uMax[a]) << "trial " << trial;
        kept += static_cast<int>(bounded.size());
        dropped += static_cast<int>(unbounded - bounded.size());
    }
    EXPECT_GT(kept, 500);
    EXPECT_GT(dropped, 500);
}
