#include "flatlattice/FlatStateSpace.h"
#include "flatlattice/GridValidityChecker.h"
#include "flatlattice/OccupancyGrid.h"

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

namespace
{
    std::string writeGrid(const std::string &name, const std::string &text)
    {
        const std::string path = flatlattice::test::tempDir() + "grid_" + name + ".yaml";
        std::ofstream(path) << text;
        return path;
    }

    /// A random 3-D grid in the authors' format.
    std::string randomGrid3d(flatlattice::test::Random &rng, int nx, int ny, int nz, double fill)
    {
        std::ostringstream s;
        s << "- start: [0.25, 0.25, 0.25]\n- goal: [1, 1, 1]\n- origin: [-0.5, 0.25, 0]\n- dim: [" << nx << ", " << ny
          << ", " << nz << "]\n- resolution: 0.1\n- data: [";
        for (int i = 0; i < nx * ny * nz; ++i)
            s << (i ? ", " : "") << (rng.uniform(0, 1) < fill ? 100 : (rng.uniform(0, 1) < 0.5 ? 0 : -1));
        s << "]\n";
        return s.str();
    }

    /// Exact distance from p to the blocked region: occupied cell boxes and the outside of the grid.
    double blockedDistance(const OccupancyGrid &g, const Vec3 &p)
    {
        if (g.blocked(p))
            return 0.0;
        double best = 1e18;
        const Vec3 lo = g.origin(), hi = g.upper();
        for (unsigned int a = 0; a < g.dim(); ++a)
            best = std::min({best, p[a] - lo[a], hi[a] - p[a]});
        const auto &n = g.cells();
        for (int z = 0; z < n.z(); ++z)
            for (int y = 0; y < n.y(); ++y)
                for (int x = 0; x < n.x(); ++x)
                {
                    const Vec3 c0 = lo + Vec3(x, y, z) * g.resolution();
                    const Vec3 centre = c0 + Vec3::Constant(0.5 * g.resolution());
                    if (!g.blocked(g.dim() == 2 ? Vec3(centre.x(), centre.y(), 0.0) : centre))
                        continue;
                    Vec3 c1 = c0 + Vec3::Constant(g.resolution());
                    Vec3 gap = (c0 - p).cwiseMax(p - c1).cwiseMax(0.0);
                    if (g.dim() == 2)
                        gap.z() = 0.0;
                    best = std::min(best, gap.norm());
                }
        return best;
    }
}  // namespace

TEST(OccupancyGrid, ReadsTheCorridor)
{
    const auto g = OccupancyGrid::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/corridor_map.yaml");
    EXPECT_EQ(g.dim(), 2u);
    EXPECT_EQ(g.cells().x(), 799);
    EXPECT_EQ(g.cells().y(), 199);
    EXPECT_EQ(g.occupiedCount(), 35067u);  // as its README says
    EXPECT_FALSE(g.blocked(g.start()));
    EXPECT_FALSE(g.blocked(g.goal()));
    EXPECT_TRUE(g.blocked(Vec3(-0.01, 0, 0)));
}

TEST(OccupancyGrid, ClearanceBoundIsTheExactCellGap)
{
    flatlattice::test::Random rng(12);
    const auto g = OccupancyGrid::load(writeGrid("rand3", randomGrid3d(rng, 14, 11, 9, 0.01)));
    int positive = 0;
    for (int i = 0; i < 1500; ++i)
    {
        const Vec3 p(rng.uniform(-0.6, 1.0), rng.uniform(0.2, 1.4), rng.uniform(-0.1, 1.0));
        const double bound = g.clearanceBound(p);
        const double exact = blockedDistance(g, p);
        ASSERT_LE(bound, exact + 1e-12) << p.transpose();
        // the gap from p's whole cell: within one cell diagonal of the truth
        ASSERT_GE(bound, exact - std::sqrt(3.0) * g.resolution() - 1e-9) << p.transpose();
        positive += bound > 0.0;
    }
    EXPECT_GT(positive, 150);
}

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

TEST(OccupancyGrid, SampledPrimitiveCheckEqualsCheckingEveryInstant)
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

TEST(OccupancyGrid, CertifiedPrimitiveCheckMissesNoCellUnderADenseOracle)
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
            const void *token = cached.shapeToken(q);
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

TEST(OccupancyGrid, ShapeTokenGivesTheUncachedAnswerWhereverItApplies)
{
    const CorridorPrimitives corridor;
    expectTokenEqualsUncached(corridor.grid, corridor.si, 2);
    const auto [grid, si] = randomGridSetup(25, "token3");
    expectTokenEqualsUncached(grid, si, 3);
}

TEST(OccupancyGrid, FootprintCacheGivesTheUncachedAnswerOnTheCorridor)
{
    const CorridorPrimitives corridor;
    expectCachedEqualsUncached(corridor.grid, corridor.si, 2);
}

TEST(OccupancyGrid, FootprintCacheGivesTheUncachedAnswerIn3D)
{
    const auto [grid, si] = randomGridSetup(22, "foot3");
    expectCachedEqualsUncached(grid, si, 3);
}

// Found by the cache's test: a primitive leaving the face of a blocked cell touches it (cells are
// closed), in both modes; the uncached check used to pass it by a rounding of its first piece.
TEST(OccupancyGrid, PrimitiveLeavingABlockedCellsFaceTouchesIt)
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

TEST(OccupancyGrid, FootprintCacheIsSharedSafelyByThreads)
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

TEST(OccupancyGrid, BadFilesNameTheProblem)
{
    struct Case
    {
        std::string name, text, expect;
    };
    const std::vector<Case> cases{
        {"notseq", "start: [0, 0]\n", "sequence of six"},
        {"order", "- goal: [0, 0]\n- start: [0, 0]\n- origin: [0, 0]\n- dim: [1, 1]\n- resolution: 1\n- data: [0]\n",
         "entry 0 must be the single key \"start\""},
        {"dim", "- start: [0, 0]\n- goal: [0, 0]\n- origin: [0, 0]\n- dim: [1]\n- resolution: 1\n- data: [0]\n",
         "\"dim\" must list 2 or 3"},
        {"res", "- start: [0, 0]\n- goal: [0, 0]\n- origin: [0, 0]\n- dim: [1, 1]\n- resolution: -1\n- data: [0]\n",
         "\"resolution\" must be finite and > 0"},
        {"count", "- start: [0, 0]\n- goal: [0, 0]\n- origin: [0, 0]\n- dim: [2, 1]\n- resolution: 1\n- data: [0]\n",
         "\"data\" must list 2 cells"},
        {"type", "- start: [0, 0]\n- goal: [0, 0]\n- origin: [0, x]\n- dim: [1, 1]\n- resolution: 1\n- data: [0]\n",
         "wrong type"},
        {"yaml", "- start: [0, 0\n", "malformed YAML"},
    };
    for (const Case &c : cases)
    {
        const std::string path = writeGrid(c.name, c.text);
        try
        {
            OccupancyGrid::load(path);
            ADD_FAILURE() << c.name;
        }
        catch (const std::runtime_error &e)
        {
            EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << c.name << ": " << e.what();
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(OccupancyGrid::load(flatlattice::test::tempDir() + "no_such.yaml"), std::runtime_error);
}

TEST(OccupancyGrid, CheckerRejectsMisuse)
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
TEST(OccupancyGrid, DirectDataListEqualsYamlCpp)
{
    flatlattice::test::Random rng;
    const std::string flow = randomGrid3d(rng, 13, 9, 7, 0.3);
    std::string block = flow.substr(0, flow.find("- data: [")) + "- data:\n";
    {
        const std::string list = flow.substr(flow.find('[', flow.find("- data:")) + 1);
        std::istringstream values(list.substr(0, list.find(']')));
        std::string v;
        while (std::getline(values, v, ','))
            block += "    - " + v.substr(v.find_first_not_of(' ')) + "\n";
    }
    // line breaks and blanks inside the flow list, as the authors' writer leaves them
    std::string wrapped = flow;
    for (std::size_t i = wrapped.find("- data: [") + 20; i < wrapped.size(); i += 97)
        if (wrapped[i] == ' ')
            wrapped[i] = '\n';
    const OccupancyGrid a = OccupancyGrid::load(writeGrid("flow", flow));
    const OccupancyGrid b = OccupancyGrid::load(writeGrid("block", block));
    const OccupancyGrid c = OccupancyGrid::load(writeGrid("wrapped", wrapped));
    ASSERT_EQ(a.occupiedCount(), b.occupiedCount());
    ASSERT_EQ(a.occupiedCount(), c.occupiedCount());
    EXPECT_GT(a.occupiedCount(), 0u);
    for (int z = 0; z < 7; ++z)
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 13; ++x)
            {
                const Vec3 p = a.origin() + (Vec3(x, y, z).array() + 0.5).matrix() * a.resolution();
                ASSERT_EQ(a.blocked(p), b.blocked(p));
                ASSERT_EQ(a.blocked(p), c.blocked(p));
            }
    // values beyond plain integers: yaml-cpp's answer (hex is read, a word and 2^31 are not)
    const std::string head = "- start: [0, 0]\n- goal: [1, 1]\n- origin: [0, 0]\n- dim: [2, 1]\n- resolution: 1\n";
    EXPECT_EQ(OccupancyGrid::load(writeGrid("hex", head + "- data: [0x64, 0]\n")).occupiedCount(), 1u);
    EXPECT_THROW(OccupancyGrid::load(writeGrid("word", head + "- data: [full, 0]\n")), std::runtime_error);
    EXPECT_THROW(OccupancyGrid::load(writeGrid("big", head + "- data: [2147483648, 0]\n")), std::runtime_error);
    EXPECT_THROW(OccupancyGrid::load(writeGrid("short", head + "- data: [100]\n")), std::runtime_error);
    EXPECT_EQ(OccupancyGrid::load(writeGrid("trailing", head + "- data: [100, -1]  \n\n")).occupiedCount(), 1u);
}
