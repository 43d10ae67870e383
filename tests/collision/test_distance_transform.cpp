// The box-gap distance transform (src/collision/DistanceTransform.h) against brute force, the oracle: on
// random occupancy in grids of 1, 2 and 3 dimensions, every cell's squared gap to the nearest
// occupied cell's box is the minimum over all occupied cells, exactly.
#include "collision/DistanceTransform.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <random>
#include <vector>

namespace
{
    double bruteForceGap(const std::vector<bool> &occupied, const std::array<std::size_t, 3> &n, std::size_t cell)
    {
        auto coords = [&](std::size_t c)
        {
            return std::array<long long, 3>{static_cast<long long>(c % n[0]), static_cast<long long>(c / n[0] % n[1]),
                                            static_cast<long long>(c / (n[0] * n[1]))};
        };
        const auto a = coords(cell);
        double best = flatlattice::detail::kFarCells;
        for (std::size_t o = 0; o < occupied.size(); ++o)
            if (occupied[o])
            {
                const auto b = coords(o);
                double sum = 0.0;
                for (int i = 0; i < 3; ++i)
                {
                    const double gap = static_cast<double>(std::max(0LL, std::llabs(a[i] - b[i]) - 1));
                    sum += gap * gap;
                }
                best = std::min(best, sum);
            }
        return best;
    }
}  // namespace

TEST(DistanceTransform, SquaredBoxGapsEqualBruteForce)
{
    std::mt19937 rng(5);
    const std::array<std::array<std::size_t, 3>, 6> sizes{
        {{{17, 1, 1}}, {{1, 13, 1}}, {{12, 9, 1}}, {{7, 8, 9}}, {{1, 1, 1}}, {{20, 3, 5}}}};
    int compared = 0;
    for (const auto &n : sizes)
        for (const double density : {0.0, 0.01, 0.1, 0.5, 1.0})
        {
            const std::size_t cells = n[0] * n[1] * n[2];
            std::vector<bool> occupied(cells);
            std::bernoulli_distribution occupy(density);
            for (std::size_t c = 0; c < cells; ++c)
                occupied[c] = occupy(rng);
            std::vector<double> d(cells);
            for (std::size_t c = 0; c < cells; ++c)
                d[c] = occupied[c] ? 0.0 : flatlattice::detail::kFarCells;
            flatlattice::detail::squaredBoxGapTransform(d, n);
            for (std::size_t c = 0; c < cells; ++c)
            {
                const double expected = bruteForceGap(occupied, n, c);
                if (expected >= flatlattice::detail::kFarCells)
                    EXPECT_GE(d[c], flatlattice::detail::kFarCells) << c;  // nothing occupied
                else
                    ASSERT_EQ(d[c], expected) << "cell " << c << " of " << n[0] << "x" << n[1] << "x" << n[2];
                ++compared;
            }
        }
    EXPECT_GT(compared, 4000);
}

// A neighbour of an occupied cell (sharing a face, an edge or a corner) has gap 0: the boxes touch.
TEST(DistanceTransform, TouchingCellsHaveNoGap)
{
    const std::array<std::size_t, 3> n{5, 5, 5};
    std::vector<double> d(125, flatlattice::detail::kFarCells);
    d[62] = 0.0;  // the centre (2, 2, 2)
    flatlattice::detail::squaredBoxGapTransform(d, n);
    for (std::size_t z = 0; z < 5; ++z)
        for (std::size_t y = 0; y < 5; ++y)
            for (std::size_t x = 0; x < 5; ++x)
            {
                const bool touching = x >= 1 && x <= 3 && y >= 1 && y <= 3 && z >= 1 && z <= 3;
                const double expected =
                    touching ? 0.0 : 1.0 * ((x == 0 || x == 4) + (y == 0 || y == 4) + (z == 0 || z == 4));
                EXPECT_EQ(d[x + 5 * (y + 5 * z)], expected) << x << " " << y << " " << z;
            }
}
