// OccupancyGrid: the authors' map format read (flow and block lists, bad files named) and the
// clearance bound against the exact distance to the blocked cells.
#include "flatlattice/collision/OccupancyGrid.h"

#include "TestUtil.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

using flatlattice::OccupancyGrid;
using flatlattice::Vec3;
using flatlattice::test::randomGrid3d;
using flatlattice::test::writeGrid;

namespace
{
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
