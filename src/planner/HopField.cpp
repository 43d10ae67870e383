#include "planner/HopField.h"

#include "core/Validate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flatlattice::detail
{
    HopField::HopField(const Vec3 &low, const Vec3 &high, unsigned int dim, double res, const Blocked &blocked,
                       const Vec3 &goal, double radius, bool perAxis, std::size_t maxVoxels)
      : dim_(dim), low_(low)
    {
        if (dim != 2 && dim != 3)
            throw std::invalid_argument("flatlattice: HopField dimension must be 2 or 3");
        requirePositive("HopField resolution", res);
        requireNonNegative("HopField goal radius", radius);
        if (maxVoxels == 0)
            throw std::invalid_argument("flatlattice: HopField maxVoxels must be > 0");
        for (unsigned int a = 0; a < dim; ++a)
            if (!std::isfinite(low[a]) || !std::isfinite(high[a]) || !(low[a] < high[a]))
                throw std::invalid_argument("flatlattice: HopField bounds must be finite with low < high (axis " +
                                            std::to_string(a) + ")");
        auto count = [&](double r)
        {
            double total = 1.0;
            for (unsigned int a = 0; a < dim; ++a)
                total *= std::max(1.0, std::ceil((high[a] - low[a]) / r));
            return total;
        };
        // coarsen until the grid fits (each step shrinks the count by about the excess)
        while (count(res) > static_cast<double>(maxVoxels))
            res *= 1.01 * std::pow(count(res) / static_cast<double>(maxVoxels), 1.0 / dim);
        res_ = res;
        inverseRes_ = 1.0 / res;
        std::size_t total = 1;
        for (unsigned int a = 0; a < dim; ++a)
        {
            n_[a] = static_cast<std::size_t>(std::max(1.0, std::ceil((high[a] - low[a]) / res)));
            total *= n_[a];
        }
        hops_.assign(total, kUnreached);
        // 0 unknown, 1 open, 2 closed
        std::vector<unsigned char> state(total, 0);
        const double halfDiagonal = 0.5 * res * std::sqrt(static_cast<double>(dim));

        auto centreOf = [&](std::size_t i)
        {
            Vec3 c = Vec3::Zero();
            for (unsigned int a = 0; a < dim; ++a)
            {
                c[a] = low[a] + (static_cast<double>(i % n_[a]) + 0.5) * res;
                i /= n_[a];
            }
            return c;
        };
        auto open = [&](std::size_t i)
        {
            if (state[i] == 0)
            {
                state[i] = blocked(centreOf(i), halfDiagonal) ? 2 : 1;
                if (state[i] == 2)
                    ++closed_;
            }
            return state[i] == 1;
        };

        // seeds: the open voxels that meet the goal region (the voxel's box against the ball or box)
        std::vector<std::size_t> frontier, next;
        for (std::size_t i = 0; i < total; ++i)
        {
            const Vec3 c = centreOf(i);
            double gap2 = 0.0, gapInf = 0.0;
            for (unsigned int a = 0; a < dim; ++a)
            {
                const double d = std::max(0.0, std::abs(goal[a] - c[a]) - 0.5 * res);
                gap2 += d * d;
                gapInf = std::max(gapInf, d);
            }
            const bool meets = perAxis ? gapInf <= radius : std::sqrt(gap2) <= radius;
            if (meets && open(i))
            {
                hops_[i] = 0;
                frontier.push_back(i);
            }
        }
        seeds_ = frontier.size();

        // breadth-first over 26-neighbours (8 in 2-D) through open voxels
        const long long nx = static_cast<long long>(n_[0]), ny = static_cast<long long>(n_[1]),
                        nz = static_cast<long long>(n_[2]);
        const int zRange = dim == 3 ? 1 : 0;
        for (std::uint32_t h = 1; !frontier.empty(); ++h)
        {
            next.clear();
            for (const std::size_t i : frontier)
            {
                const long long x = static_cast<long long>(i) % nx, y = (static_cast<long long>(i) / nx) % ny,
                                z = static_cast<long long>(i) / (nx * ny);
                for (int dz = -zRange; dz <= zRange; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx)
                        {
                            const long long X = x + dx, Y = y + dy, Z = z + dz;
                            if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz)
                                continue;
                            const auto j = static_cast<std::size_t>((Z * ny + Y) * nx + X);
                            if (hops_[j] != kUnreached || !open(j))
                                continue;
                            hops_[j] = h;
                            next.push_back(j);
                        }
            }
            frontier.swap(next);
        }
    }
}  // namespace flatlattice::detail
