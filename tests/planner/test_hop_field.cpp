#include "planner/HopField.h"

#include "TestUtil.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

using flatlattice::Vec3;
using flatlattice::detail::HopField;

namespace
{
    /// Discs (vertical cylinders) of obstacle and a round body of radius m: a centre x is valid when
    /// |x - d| > R_d + m for every disc.
    struct Discs
    {
        std::vector<std::pair<Vec3, double>> discs;
        double m = 0.2;

        bool valid(const Vec3 &x) const
        {
            for (const auto &[d, r] : discs)
                if ((x - d).head<2>().norm() <= r + m)
                    return false;
            return true;
        }
        /// The segment a-b keeps every point valid (exact point-segment distance).
        bool segmentValid(const Vec3 &a, const Vec3 &b) const
        {
            const Eigen::Vector2d ab = (b - a).head<2>();
            for (const auto &[d, r] : discs)
            {
                const Eigen::Vector2d ad = (d - a).head<2>();
                const double t = std::clamp(ad.dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
                if ((ad - t * ab).norm() <= r + m)
                    return false;
            }
            return true;
        }
        /// The HopField's predicate: some disc, grown by m, covers the whole ball of `radius`.
        bool blocked(const Vec3 &c, double radius) const
        {
            for (const auto &[d, r] : discs)
                if ((c - d).head<2>().norm() + radius <= r + m)
                    return true;
            return false;
        }
    };

    /// L-infinity lengths of valid polygonal paths from each point of a fine grid (spacing h) to
    /// the goal ball, by Dijkstra over 8-neighbours joined by valid segments: each is the length of
    /// a real valid path, so no lower bound may exceed it. Infinite where the fine grid finds none.
    std::vector<double> fineLengths(const Discs &world, const Vec3 &low, int nx, int ny, double h, const Vec3 &goal,
                                    double radius)
    {
        const double inf = std::numeric_limits<double>::infinity();
        std::vector<double> dist(static_cast<std::size_t>(nx * ny), inf);
        auto point = [&](int i, int j) { return Vec3(low.x() + (i + 0.5) * h, low.y() + (j + 0.5) * h, 0.0); };
        using Item = std::pair<double, int>;
        std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                if ((point(i, j) - goal).norm() <= radius && world.valid(point(i, j)))
                {
                    dist[static_cast<std::size_t>(j * nx + i)] = 0.0;
                    open.push({0.0, j * nx + i});
                }
        while (!open.empty())
        {
            const auto [d, k] = open.top();
            open.pop();
            if (d > dist[static_cast<std::size_t>(k)])
                continue;
            const int i = k % nx, j = k / nx;
            for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di)
                {
                    const int I = i + di, J = j + dj;
                    if ((di == 0 && dj == 0) || I < 0 || J < 0 || I >= nx || J >= ny)
                        continue;
                    const double nd = d + h;  // L-infinity length of a step to an 8-neighbour
                    auto &slot = dist[static_cast<std::size_t>(J * nx + I)];
                    if (nd < slot && world.valid(point(I, J)) && world.segmentValid(point(i, j), point(I, J)))
                    {
                        slot = nd;
                        open.push({nd, J * nx + I});
                    }
                }
        }
        return dist;
    }
}  // namespace

// The bound never exceeds the L-infinity length of a real valid path (fine-grid Dijkstra over valid
// segments), on random disc worlds; where it says "no path", the fine grid finds none either; and
// around obstacles it knows more than the straight line.
TEST(HopField, NeverExceedsTheLengthOfAValidPath)
{
    flatlattice::test::Random rng;
    const Vec3 low(0, 0, 0), high(6, 4, 0);
    int detours = 0;
    for (int trial = 0; trial < 12; ++trial)
    {
        Discs world;
        world.m = rng.uniform(0.1, 0.3);
        const int n = rng.integer(4, 14);
        for (int k = 0; k < n; ++k)
            world.discs.push_back({Vec3(rng.uniform(1.0, 5.0), rng.uniform(0.0, 4.0), 0.0), rng.uniform(0.1, 0.6)});
        const Vec3 goal(5.6, rng.uniform(0.5, 3.5), 0.0);
        const double radius = 0.3;
        const double res = rng.uniform(0.08, 0.25);
        const HopField field(
            low, high, 2, res, [&](const Vec3 &c, double r) { return world.blocked(c, r); }, goal, radius, false);
        const double h = 0.04;
        const int nx = 150, ny = 100;
        const auto fine = fineLengths(world, low, nx, ny, h, goal, radius);
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
            {
                const Vec3 x(low.x() + (i + 0.5) * h, low.y() + (j + 0.5) * h, 0.0);
                if (!world.valid(x))
                    continue;
                const double bound = field.lowerBound(x);
                const double length = fine[static_cast<std::size_t>(j * nx + i)];
                ASSERT_LE(bound, length + 1e-9) << "trial " << trial << " at " << x.transpose();
                const double straight = std::max(0.0, (x - goal).head<2>().cwiseAbs().maxCoeff() - radius);
                if (std::isfinite(bound) && bound > straight + 1.0)
                    ++detours;
            }
    }
    EXPECT_GT(detours, 10);  // the obstacles lengthen the bound well beyond the straight line somewhere
}

// Without obstacles the bound is the L-infinity distance to the goal region within two voxels.
TEST(HopField, IsTightInFreeSpace)
{
    flatlattice::test::Random rng;
    const Vec3 low(-2, -2, 0), high(3, 2, 2), goal(2.5, 0, 1);
    const double res = 0.1, radius = 0.2;
    const HopField field(
        low, high, 3, res, [](const Vec3 &, double) { return false; }, goal, radius, false);
    EXPECT_EQ(field.closedVoxels(), 0u);
    for (int k = 0; k < 2000; ++k)
    {
        const Vec3 p(rng.uniform(-2, 3), rng.uniform(-2, 2), rng.uniform(0, 2));
        // the straight path to the ball's nearest point is valid: no bound may exceed its length
        const Vec3 nearest = goal + radius * (p - goal) / std::max((p - goal).norm(), 1e-300);
        const double bound = field.lowerBound(p);
        ASSERT_LE(bound, (p - nearest).cwiseAbs().maxCoeff() + 1e-9);
        const double linf = std::max(0.0, (p - goal).cwiseAbs().maxCoeff() - radius);  // <= any path's
        ASSERT_GE(bound, linf - 3 * res);
    }
}

// A wall with a window in 3-D: a body too wide for the window finds no path (infinite bound behind
// the wall, and nothing closed on the goal's side is reported unreachable); one that fits is
// charged the detour through the window.
TEST(HopField, AWallAndItsWindow)
{
    const Vec3 low(0, -2, 0), high(6, 2, 3), goal(5, 1.5, 1.5);
    // the wall: the slab x in [2.9, 3.1] but for the window |y| < 0.5, |z - 1.5| < 0.5
    // a ball body of radius m: blocked when the whole ball of `r` is within m of the wall solid
    auto blockedFor = [&](double m)
    {
        return [&, m](const Vec3 &c, double r)
        {
            const double reach = m - r;
            if (reach < 0.0)
                return false;
            // distance from c to the wall solid (a slab minus the window), computed exactly
            const double dx = std::max(0.0, std::abs(c.x() - 3.0) - 0.1);
            const double dyIn = 0.5 - std::abs(c.y()), dzIn = 0.5 - std::abs(c.z() - 1.5);
            const double inside = std::min(std::max(dyIn, 0.0), std::max(dzIn, 0.0));  // to the window's rim
            const double d = std::hypot(dx, dyIn > 0.0 && dzIn > 0.0 ? inside : 0.0);
            return d <= reach;
        };
    };
    const HopField narrow(low, high, 3, 0.05, blockedFor(0.6), goal, 0.3, false);
    EXPECT_TRUE(std::isinf(narrow.lowerBound(Vec3(1, 0, 1.5))));
    EXPECT_TRUE(std::isfinite(narrow.lowerBound(Vec3(4.5, 0, 1.5))));
    // just across the wall from the start, 1 m away, but the window is to the side: the centre
    // keeps 0.2 m from the wall, so it must be within |y| <= 0.3 for x in [2.7, 3.3]; the path
    // (2.5, -1.8) -> (2.7, -0.3) -> (3.3, -0.3) -> the ball around (3.5, -1.8) is 1.5 + 0.6 + 1.2
    // of L-infinity length
    const Vec3 start(2.5, -1.8, 1.5), across(3.5, -1.8, 1.5);
    const HopField wide(low, high, 3, 0.05, blockedFor(0.2), across, 0.3, false);
    const double behind = wide.lowerBound(start);
    EXPECT_TRUE(std::isfinite(behind));
    EXPECT_GT(behind, (start - across).cwiseAbs().maxCoeff() - 0.3 + 1.5);
    EXPECT_LE(behind, 3.3 + 1e-9);
}

TEST(HopField, RejectsBadArgumentsAndCoarsensToFit)
{
    auto none = [](const Vec3 &, double) { return false; };
    EXPECT_THROW(HopField(Vec3(0, 0, 0), Vec3(1, 1, 1), 4, 0.1, none, Vec3::Zero(), 0.1, false), std::invalid_argument);
    EXPECT_THROW(HopField(Vec3(0, 0, 0), Vec3(1, 1, 1), 3, 0.0, none, Vec3::Zero(), 0.1, false), std::invalid_argument);
    EXPECT_THROW(HopField(Vec3(1, 0, 0), Vec3(0, 1, 1), 3, 0.1, none, Vec3::Zero(), 0.1, false), std::invalid_argument);
    EXPECT_THROW(HopField(Vec3(0, 0, 0), Vec3(1, 1, 1), 3, 0.1, none, Vec3::Zero(), -1.0, false),
                 std::invalid_argument);
    const HopField coarse(Vec3(0, 0, 0), Vec3(100, 100, 10), 3, 0.01, none, Vec3(50, 50, 5), 1.0, false, 100000);
    EXPECT_LE(coarse.voxels(), 100000u);
    EXPECT_GT(coarse.resolution(), 0.01);
    // a goal region whose voxels are all closed: unreachable everywhere
    const HopField sealed(
        Vec3(0, 0, 0), Vec3(4, 4, 0), 2, 0.1, [](const Vec3 &c, double) { return (c - Vec3(2, 2, 0)).norm() < 0.5; },
        Vec3(2, 2, 0), 0.2, false);
    EXPECT_FALSE(sealed.reachable());
    EXPECT_TRUE(std::isinf(sealed.lowerBound(Vec3(0.5, 0.5, 0))));
}
