// GridValidityChecker: states and primitives in an OccupancyGrid, the sampled and certified checks
// against dense oracles, the footprint cache and its shape tokens against the uncached answers.
#include "flatlattice/collision/GridValidityChecker.h"
#include "flatlattice/collision/OccupancyGrid.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/SpaceInformation.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

using flatlattice::FlatState;
using flatlattice::OccupancyGrid;
using flatlattice::Primitive;
using flatlattice::Vec3;
using flatlattice::test::randomGrid3d;
using flatlattice::test::writeGrid;

namespace
{
    /// The corridor map (read once) and a 2-D acceleration space over it, for the primitive checks.
    struct CorridorPrimitives
    {
        std::shared_ptr<const OccupancyGrid> grid;
        std::shared_ptr<ompl::base::SpaceInformation> si;
        CorridorPrimitives()
        {
            static const auto corridor = std::make_shared<const OccupancyGrid>(
                OccupancyGrid::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/corridor_map.yaml"));
            grid = corridor;
            auto space = std::make_shared<flatlattice::FlatStateSpace>(2, 2, flatlattice::FlatLimits{3.0, 3.0, 3.0});
            space->setPositionBounds(grid->origin(), grid->upper());
            si = std::make_shared<ompl::base::SpaceInformation>(space);
        }
        /// A random acceleration primitive somewhere in the corridor.
        static Primitive random(flatlattice::test::Random &rng)
        {
            FlatState s;
            s.p() = Vec3(rng.uniform(1, 39), rng.uniform(-4, 4), 0);
            s.v() = rng.vector(2.0, 2);
            return Primitive(s, rng.vector(1.0, 2), rng.uniform(0.2, 2.0), 2, 2);
        }
        /// Every instant t_i = i T / n with n pieces of at most `spacing` of path is in a free cell.
        bool freeAtInstants(const Primitive &p, double spacing) const
        {
            const double T = p.duration();
            const auto n = std::max(1u, static_cast<unsigned int>(std::ceil(p.maxNorm(1) * T / spacing)));
            for (unsigned int k = 0; k <= n; ++k)
                if (grid->blocked(p.derivative(0, T * k / n)))
                    return false;
            return true;
        }
    };

    flatlattice::GridCheckSettings sampledMode()
    {
        flatlattice::GridCheckSettings s;
        s.certified = false;
        return s;
    }
}  // namespace

TEST(GridValidityChecker, SampledPrimitiveCheckEqualsCheckingEveryInstant)
{
    const CorridorPrimitives corridor;
    const flatlattice::GridValidityChecker checker(corridor.si, corridor.grid, sampledMode());
    flatlattice::test::Random rng(13);
    int invalid = 0;
    for (int i = 0; i < 4000; ++i)
    {
        const Primitive p = CorridorPrimitives::random(rng);
        const bool expected = corridor.freeAtInstants(p, checker.spacing());
        ASSERT_EQ(checker.isPrimitiveValid(p), expected) << i;
        invalid += !expected;
    }
    EXPECT_GT(invalid, 400);
    EXPECT_LT(invalid, 3600);
}

TEST(GridValidityChecker, CertifiedPrimitiveCheckMissesNoCellUnderADenseOracle)
{
    const CorridorPrimitives corridor;
    const flatlattice::GridValidityChecker certified(corridor.si, corridor.grid),
        sampled(corridor.si, corridor.grid, sampledMode());
    flatlattice::test::Random rng(13);
    int blocked = 0, cornersCut = 0, overCautious = 0;
    const int count = 4000;
    for (int i = 0; i < count; ++i)
    {
        const Primitive p = CorridorPrimitives::random(rng);
        const bool free = corridor.freeAtInstants(p, 2e-4);  // the oracle: every 0.2 mm of path (cells are 5 cm)
        const bool ok = certified.isPrimitiveValid(p);
        if (!free)
        {
            ++blocked;
            EXPECT_FALSE(ok) << "primitive " << i << " enters a blocked cell";
        }
        else
            overCautious += !ok;  // grazes closer than the oracle's step, or rounding
        cornersCut += !free && sampled.isPrimitiveValid(p);
    }
    EXPECT_GT(blocked, 400);
    EXPECT_LE(overCautious, count / 200) << "certified, but not useless";
    EXPECT_GT(cornersCut, 0) << "the sampled check cuts corners (why the certified one is the default)";
    RecordProperty("corners_cut_by_sampled", cornersCut);
    RecordProperty("over_cautious", overCautious);
}

namespace
{
    /// Primitives as a lattice makes them: starts on a few places of a position lattice (some on
    /// cell faces), velocities and inputs on grids, one duration; so shapes and places repeat.
    std::vector<Primitive> latticePrimitives(flatlattice::test::Random &rng, const OccupancyGrid &g, unsigned int order,
                                             int count)
    {
        const unsigned int dim = g.dim();
        // a lattice through a cell corner and one through an arbitrary point
        const Vec3 offsets[2] = {g.origin(), g.origin() + Vec3(0.0123, 0.0371, dim == 3 ? 0.0297 : 0.0)};
        const double step = 0.25 * g.resolution() * 4.0;  // lattice positions 1 cell apart
        std::vector<Primitive> prims;
        for (int i = 0; i < count; ++i)
        {
            FlatState s;
            for (unsigned int a = 0; a < dim; ++a)
            {
                const int n = static_cast<int>(g.cells()[static_cast<int>(a)] * g.resolution() / step);
                s.p()[a] = offsets[i % 2][a] + step * rng.integer(1, n - 2);
                s.v()[a] = 0.5 * rng.integer(-2, 2);
                if (order >= 3)
                    s.a()[a] = 0.5 * rng.integer(-1, 1);
            }
            Vec3 u = Vec3::Zero();
            for (unsigned int a = 0; a < dim; ++a)
                u[a] = 0.5 * rng.integer(-1, 1);
            prims.emplace_back(s, u, 0.5, order, dim);
        }
        return prims;
    }

    flatlattice::GridCheckSettings uncached()
    {
        flatlattice::GridCheckSettings s;
        s.footprintCache = false;
        return s;
    }

    /// Each primitive three times through the cached checker (so its footprint is made and used):
    /// always the uncached certified answer, and never free when a dense look misses a cell.
    void expectCachedEqualsUncached(const std::shared_ptr<const OccupancyGrid> &grid,
                                    const ompl::base::SpaceInformationPtr &si, unsigned int order)
    {
        const flatlattice::GridValidityChecker cached(si, grid), plain(si, grid, uncached());
        flatlattice::test::Random rng(21);
        const auto prims = latticePrimitives(rng, *grid, order, 3000);
        int blocked = 0, free = 0;
        for (int round = 0; round < 3; ++round)
            for (std::size_t i = 0; i < prims.size(); ++i)
            {
                const bool expected = plain.isPrimitiveValid(prims[i]);
                ASSERT_EQ(cached.isPrimitiveValid(prims[i]), expected) << "round " << round << " primitive " << i;
                if (round > 0)
                    continue;
                blocked += !expected;
                free += expected;
                const double T = prims[i].duration();
                bool denseFree = true;
                for (int k = 0; k <= 4000 && denseFree; ++k)
                    denseFree = !grid->blocked(prims[i].derivative(0, T * k / 4000));
                if (!denseFree)
                {
                    EXPECT_FALSE(expected) << "primitive " << i << " enters a blocked cell";
                }
            }
        EXPECT_GT(blocked, 300);
        EXPECT_GT(free, 300);
        EXPECT_GT(cached.footprintCount(), 100u);
        EXPECT_EQ(plain.footprintCount(), 0u);
        ::testing::Test::RecordProperty("footprints", static_cast<int>(cached.footprintCount()));
    }
}  // namespace

namespace
{
    /// A shape's token, moved by whole cells (the same place in the cell) and by arbitrary offsets:
    /// wherever the token answers, it is the uncached certified answer for the moved primitive;
    /// it answers nearly every whole-cell move inside the grid and (nearly) no move to another place.
    void expectTokenEqualsUncached(const std::shared_ptr<const OccupancyGrid> &grid,
                                   const ompl::base::SpaceInformationPtr &si, unsigned int order)
    {
        const flatlattice::GridValidityChecker cached(si, grid), plain(si, grid, uncached());
        flatlattice::test::Random rng(24);
        const unsigned int dim = grid->dim();
        const auto prims = latticePrimitives(rng, *grid, order, 300);
        int answered = 0, blocked = 0, free = 0, wholeInside = 0, wholeAnswered = 0;
        for (const Primitive &q : prims)
        {
            const flatlattice::ShapeToken token = cached.shapeToken(q);
            ASSERT_NE(token, nullptr);
            EXPECT_EQ(plain.shapeToken(q), nullptr);
            EXPECT_FALSE(plain.isTranslatedValid(token, q.start().p()).has_value());
            for (int move = 0; move < 40; ++move)
            {
                const bool wholeCells = move % 2 == 0;
                FlatState s = q.start();
                for (unsigned int a = 0; a < dim; ++a)
                {
                    const int cells = grid->cells()[static_cast<int>(a)] / 4;  // mostly inside the grid
                    s.p()[a] += wholeCells ? grid->resolution() * rng.integer(-cells, cells)
                                           : rng.uniform(-cells, cells) * grid->resolution();
                }
                const Primitive moved(s, q.input(), q.duration(), q.order(), dim);
                const std::optional<bool> answer = cached.isTranslatedValid(token, s.p());
                bool inside = true;
                for (unsigned int a = 0; a < dim; ++a)
                    inside = inside && s.p()[a] > grid->origin()[a] && s.p()[a] < grid->upper()[a];
                wholeInside += wholeCells && inside;
                if (!answer)
                    continue;
                ++answered;
                wholeAnswered += wholeCells;
                const bool expected = plain.isPrimitiveValid(moved);
                ASSERT_EQ(*answer, expected)
                    << "move " << move << " from " << q.start().p().transpose() << " to " << s.p().transpose();
                blocked += !expected;
                free += expected;
            }
        }
        EXPECT_GT(blocked, 300);
        EXPECT_GT(free, 300);
        // a whole-cell move keeps the place but for rounding (a start on a cell's face may round
        // into the next cell); arbitrary offsets land elsewhere in their cells
        EXPECT_GT(wholeAnswered, 0.8 * wholeInside);
        EXPECT_LT(answered - wholeAnswered, 10);
        ::testing::Test::RecordProperty("answered", answered);
        ::testing::Test::RecordProperty("blocked", blocked);
    }
}  // namespace

namespace
{
    /// A random 3-D grid of 40 x 36 x 30 cells (4 % occupied) and a jerk space over it.
    std::pair<std::shared_ptr<const OccupancyGrid>, ompl::base::SpaceInformationPtr> randomGridSetup(
        unsigned int seed, const std::string &name)
    {
        flatlattice::test::Random rng(seed);
        const auto grid = std::make_shared<const OccupancyGrid>(
            OccupancyGrid::load(writeGrid(name, randomGrid3d(rng, 40, 36, 30, 0.04))));
        auto space = std::make_shared<flatlattice::FlatStateSpace>(3, 3, flatlattice::FlatLimits{3.0, 3.0, 3.0});
        space->setPositionBounds(grid->origin(), grid->upper());
        return {grid, std::make_shared<ompl::base::SpaceInformation>(space)};
    }
}  // namespace

TEST(GridValidityChecker, ShapeTokenGivesTheUncachedAnswerWhereverItApplies)
{
    const CorridorPrimitives corridor;
    expectTokenEqualsUncached(corridor.grid, corridor.si, 2);
    const auto [grid, si] = randomGridSetup(25, "token3");
    expectTokenEqualsUncached(grid, si, 3);
}

TEST(GridValidityChecker, FootprintCacheGivesTheUncachedAnswerOnTheCorridor)
{
    const CorridorPrimitives corridor;
    expectCachedEqualsUncached(corridor.grid, corridor.si, 2);
}

TEST(GridValidityChecker, FootprintCacheGivesTheUncachedAnswerIn3D)
{
    const auto [grid, si] = randomGridSetup(22, "foot3");
    expectCachedEqualsUncached(grid, si, 3);
}

// Found by the cache's test: a primitive leaving the face of a blocked cell touches it (cells are
// closed), in both modes; the uncached check used to pass it by a rounding of its first piece.
TEST(GridValidityChecker, PrimitiveLeavingABlockedCellsFaceTouchesIt)
{
    const CorridorPrimitives corridor;
    const flatlattice::GridValidityChecker cached(corridor.si, corridor.grid),
        plain(corridor.si, corridor.grid, uncached());
    FlatState s;
    s.p() = Vec3(15.25, -1.4, 0.0);  // on the lower face of the blocked row y in [-1.4, -1.35]
    s.v() = Vec3(0.0, -1.0, 0.0);    // moving away from it
    ASSERT_TRUE(corridor.grid->blocked(Vec3(15.25, -1.375, 0.0)));
    const Primitive p(s, Vec3::Zero(), 0.5, 2, 2);
    for (int i = 0; i < 3; ++i)
    {
        EXPECT_FALSE(plain.isPrimitiveValid(p));
        EXPECT_FALSE(cached.isPrimitiveValid(p)) << "look " << i;
    }
    // at rest on the face, or a rounding off it, it touches the cell too (the uncached check used
    // to look at the point's own cell only, and the cached one at the dilated footprint)
    for (double off : {0.0, -5e-16, -5e-7})
    {
        FlatState rest;
        rest.p() = s.p() + Vec3(0.0, off, 0.0);
        const Primitive still(rest, Vec3::Zero(), 0.5, 2, 2);
        EXPECT_FALSE(plain.isPrimitiveValid(still)) << off;
        EXPECT_FALSE(cached.isPrimitiveValid(still)) << off;
        EXPECT_FALSE(cached.isPrimitiveValid(still)) << off;
    }
    // 2 um below the face it is free
    s.p().y() -= 2e-6;
    const Primitive q(s, Vec3::Zero(), 0.5, 2, 2);
    EXPECT_TRUE(plain.isPrimitiveValid(q));
    EXPECT_TRUE(cached.isPrimitiveValid(q));
    EXPECT_TRUE(cached.isPrimitiveValid(q));
}

TEST(GridValidityChecker, FootprintCacheIsSharedSafelyByThreads)
{
    const CorridorPrimitives corridor;
    const flatlattice::GridValidityChecker plain(corridor.si, corridor.grid, uncached());
    const flatlattice::GridValidityChecker cached(corridor.si, corridor.grid);
    flatlattice::test::Random rng(23);
    const auto prims = latticePrimitives(rng, *corridor.grid, 2, 2000);
    std::vector<char> serial(prims.size());
    for (std::size_t i = 0; i < prims.size(); ++i)
        serial[i] = plain.isPrimitiveValid(prims[i]);
    // four threads fill and read one cache at once, each in its own order
    const std::size_t kThreads = 4;
    std::vector<std::vector<char>> parallel(4, std::vector<char>(3 * prims.size()));
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < kThreads; ++t)
        threads.emplace_back(
            [&, t]
            {
                for (std::size_t i = 0; i < parallel[t].size(); ++i)
                    parallel[t][i] = cached.isPrimitiveValid(prims[(i * (2 * t + 1) + 97 * t) % prims.size()]);
            });
    for (auto &th : threads)
        th.join();
    for (std::size_t t = 0; t < kThreads; ++t)
        for (std::size_t i = 0; i < parallel[t].size(); ++i)
            ASSERT_EQ(parallel[t][i], serial[(i * (2 * t + 1) + 97 * t) % prims.size()])
                << "thread " << t << " case " << i;
    EXPECT_GT(cached.footprintCount(), 100u);
}

TEST(GridValidityChecker, CheckerRejectsMisuse)
{
    auto grid = std::make_shared<OccupancyGrid>(
        OccupancyGrid::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/corridor_map.yaml"));
    auto space3 = std::make_shared<flatlattice::FlatStateSpace>(3, 2);
    auto si3 = std::make_shared<ompl::base::SpaceInformation>(space3);
    EXPECT_THROW(flatlattice::GridValidityChecker(si3, grid), std::invalid_argument);
    auto space2 = std::make_shared<flatlattice::FlatStateSpace>(2, 2);
    auto si2 = std::make_shared<ompl::base::SpaceInformation>(space2);
    EXPECT_THROW(flatlattice::GridValidityChecker(si2, nullptr), std::invalid_argument);
    flatlattice::GridCheckSettings bad;
    bad.spacing = -1;
    EXPECT_THROW(flatlattice::GridValidityChecker(si2, grid, bad), std::invalid_argument);
}

// The data list read directly (a flow list of plain integers) gives the grid yaml-cpp gives for the
// same values written as a block list, which it reads itself; a list it cannot read as plain
// integers goes to yaml-cpp whole and fails or succeeds as there.
