/// @file HopField.h
/// @brief An obstacle-aware lower bound on the distance to a goal region: breadth-first hop counts
/// over a voxel grid of the position bounds (internal header).
#pragma once

#include "flatlattice/core/Types.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace flatlattice::detail
{
    /// @brief Hop counts from every voxel to a goal region through voxels that may hold the body's
    /// centre, and the lower bound on path length they give.
    ///
    /// The position bounds are cut into cubic voxels of edge `res` (the last voxel of an axis may
    /// reach past the bound). A voxel is closed when `blocked(centre, halfDiagonal)` says that no
    /// point of the ball of that radius around its centre can hold the body's centre in a valid
    /// state; every other voxel is open. Goal voxels are the open voxels that meet the goal region
    /// (the ball of `radius` around `goal`, or the box of half-width `radius` when `perAxis`).
    /// hops(v) is the least number of steps between 26-neighbours, through open voxels, from v
    /// to a goal voxel.
    ///
    /// The bound: a path of the centre from x to the goal region that stays in valid positions
    /// lies in open voxels. Points taken along it at L-infinity arc length `res` apart are at most
    /// one voxel apart on every axis, so their voxels form a 26-chain of open voxels from x's
    /// voxel to a goal voxel, of at most ceil(L / res) steps, L the path's L-infinity length:
    /// L >= res (hops - 1). Speeds bounded by v_max (per axis, or in the Euclidean norm, which
    /// bounds every axis too) then need a time T >= res (hops - 1) / v_max. A voxel from which no
    /// chain reaches the goal has hops infinite: no valid path exists from there.
    ///
    /// Built once (memory: 5 bytes per voxel); queries are two look-ups, thread-safe.
    class HopField
    {
    public:
        /// `blocked(centre, radius)`: true only if no position within `radius` of `centre` is a
        /// valid position of the body's centre (false when unsure). Called at most once per voxel,
        /// for the voxels the breadth-first search reaches.
        using Blocked = std::function<bool(const Vec3 &centre, double radius)>;

        /// @param dim      2 (x, y; z ignored) or 3
        /// @param res      voxel edge, metres (> 0); coarsened so that there are at most maxVoxels
        /// @throws std::invalid_argument for bad bounds, dimension, resolution, radius or maxVoxels
        HopField(const Vec3 &low, const Vec3 &high, unsigned int dim, double res, const Blocked &blocked,
                 const Vec3 &goal, double radius, bool perAxis, std::size_t maxVoxels = std::size_t{1} << 24);

        /// Lower bound on the L-infinity length of any valid path of the centre from `p` to the
        /// goal region: res (hops - 1), at least 0; +infinity when no chain of open voxels reaches
        /// the goal from p's voxel; 0 outside the grid (no information).
        double lowerBound(const Vec3 &p) const
        {
            const std::size_t i = indexOf(p);
            if (i == kOutside)
                return 0.0;
            const std::uint32_t h = hops_[i];
            if (h == kUnreached)
                return std::numeric_limits<double>::infinity();
            return h <= 1 ? 0.0 : res_ * static_cast<double>(h - 1);
        }

        double resolution() const { return res_; }
        std::size_t voxels() const { return hops_.size(); }
        /// Voxels found closed by the breadth-first search (for tests and logs).
        std::size_t closedVoxels() const { return closed_; }
        /// Whether any goal voxel is open: when none is, every bound is infinite.
        bool reachable() const { return seeds_ > 0; }

    private:
        static constexpr std::size_t kOutside = std::numeric_limits<std::size_t>::max();
        static constexpr std::uint32_t kUnreached = std::numeric_limits<std::uint32_t>::max();

        std::size_t indexOf(const Vec3 &p) const
        {
            std::size_t index = 0;
            for (int a = static_cast<int>(dim_) - 1; a >= 0; --a)
            {
                const double x = (p[a] - low_[a]) * inverseRes_;
                if (!(x >= 0.0 && x < static_cast<double>(n_[static_cast<std::size_t>(a)])))
                    return kOutside;
                index = index * n_[static_cast<std::size_t>(a)] + static_cast<std::size_t>(x);
            }
            return index;
        }

        unsigned int dim_;
        Vec3 low_;
        double res_, inverseRes_;
        std::size_t n_[3] = {1, 1, 1};
        std::vector<std::uint32_t> hops_;
        std::size_t closed_ = 0;
        std::size_t seeds_ = 0;
    };
}  // namespace flatlattice::detail
