/// @file MeshDistanceField.h
/// @brief A triangle mesh's distance field and triangle buckets: a lower bound on the distance
/// from any point to the mesh in one look-up, and the few triangles near a body (internal header).
#pragma once

#include "flatlattice/core/Types.h"

#include "collision/DistanceTransform.h"
#include "collision/ShapeDistance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace flatlattice::detail
{
    /// @brief Voxels over a mesh's bounding box (plus padding): per voxel, a lower bound on the
    /// distance from any point of the voxel to the mesh, and the triangles that may meet the voxel.
    ///
    /// A voxel is marked for a triangle when the closed voxel box, grown by a rounding allowance,
    /// overlaps the triangle's bounding box and the triangle's plane (two of the separating axes of
    /// a box and a triangle: a voxel that holds a point of the triangle is always marked; a few
    /// near its edges that hold none may be too). The bound of voxel c is the exact gap between its
    /// box and the nearest marked voxel's box (squaredBoxGapTransform, as the point clouds'
    /// field), stored as a float rounded down: every point of the mesh lies in a marked voxel, so
    /// no point of c is nearer to the mesh. The mesh is a surface: the bound is unsigned, and a
    /// point inside a closed mesh is as far from it as from its nearest triangle.
    ///
    /// Immutable once built; every const query is thread-safe.
    class MeshDistanceField
    {
    public:
        /// @param resolution edge of the cubic voxels, metres (> 0); coarsened so that the field
        ///                   holds at most maxVoxels voxels
        /// @param padding    margin around the mesh's bounding box, metres (>= 0)
        MeshDistanceField(std::vector<TriangleShape> triangles, double resolution, double padding,
                          std::size_t maxVoxels)
          : triangles_(std::move(triangles))
        {
            lo_ = hi_ = triangles_.front().a;
            for (const TriangleShape &t : triangles_)
                for (const Vec3 *v : {&t.a, &t.b, &t.c})
                {
                    lo_ = lo_.cwiseMin(*v);
                    hi_ = hi_.cwiseMax(*v);
                }
            const Vec3 extent = (hi_ - lo_).array() + 2.0 * padding;
            double res = resolution;
            for (;;)
            {
                double voxels = 1.0;
                for (int i = 0; i < 3; ++i)
                    voxels *= std::ceil(extent[i] / res) + 1.0;
                if (voxels <= static_cast<double>(maxVoxels))
                    break;
                res *= 1.25;
            }
            res_ = res;
            origin_ = lo_.array() - padding;
            for (int i = 0; i < 3; ++i)
                n_[i] = static_cast<std::size_t>(std::ceil(extent[i] / res_)) + 1;
            const std::size_t total = n_[0] * n_[1] * n_[2];

            // buckets: counts, then offsets, then the triangle indices
            std::vector<std::uint32_t> count(total + 1, 0);
            auto forEachVoxel = [&](const TriangleShape &t, auto &&visit)
            {
                const double grow = 1e-9 * (1.0 + t.scale()) + 1e-9 * res_;
                const Vec3 tlo = t.a.cwiseMin(t.b).cwiseMin(t.c), thi = t.a.cwiseMax(t.b).cwiseMax(t.c);
                std::array<std::size_t, 3> from, to;
                for (int i = 0; i < 3; ++i)
                {
                    from[i] = cellBelow(tlo[i] - grow, i);
                    to[i] = cellBelow(thi[i] + grow, i);
                }
                const double half = 0.5 * res_ + grow;
                // the triangle's points lie within `thickness` of the plane through a with the stored
                // normal (0 but for the normal's rounding)
                const double thickness = std::max(std::abs(t.normal.dot(t.b - t.a)), std::abs(t.normal.dot(t.c - t.a)));
                const double planeReach = half * t.normal.cwiseAbs().sum() + thickness + grow;
                for (std::size_t z = from[2]; z <= to[2]; ++z)
                    for (std::size_t y = from[1]; y <= to[1]; ++y)
                        for (std::size_t x = from[0]; x <= to[0]; ++x)
                        {
                            const Vec3 index(static_cast<double>(x), static_cast<double>(y), static_cast<double>(z));
                            const Vec3 centre = origin_ + (index.array() + 0.5).matrix() * res_;
                            if (std::abs(t.normal.dot(centre - t.a)) <= planeReach)
                                visit(x + n_[0] * (y + n_[1] * z));
                        }
            };
            std::size_t entries = 0;
            for (const TriangleShape &t : triangles_)
                forEachVoxel(t,
                             [&](std::size_t v)
                             {
                                 ++count[v + 1];
                                 ++entries;
                             });
            if (entries > std::numeric_limits<std::uint32_t>::max())
                throw std::invalid_argument(
                    "flatlattice: a mesh's distance field would list more than 2^32 triangle-voxel pairs; use "
                    "a coarser FclSettings::meshFieldResolution");
            for (std::size_t v = 0; v < total; ++v)
                count[v + 1] += count[v];
            start_ = count;
            members_.resize(start_[total]);
            std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
            for (std::size_t t = 0; t < triangles_.size(); ++t)
                forEachVoxel(triangles_[t],
                             [&](std::size_t v) { members_[fill[v]++] = static_cast<std::uint32_t>(t); });

            std::vector<double> d(total);
            for (std::size_t v = 0; v < total; ++v)
                d[v] = start_[v + 1] > start_[v] ? 0.0 : kFarCells;
            squaredBoxGapTransform(d, n_);
            bound_.resize(total);
            for (std::size_t v = 0; v < total; ++v)
            {
                float f = static_cast<float>(std::sqrt(d[v]) * res_);
                while (static_cast<double>(f) > std::sqrt(d[v]) * res_)
                    f = std::nextafter(f, 0.0f);
                bound_[v] = f;
            }
        }

        double resolution() const { return res_; }
        std::size_t voxels() const { return bound_.size(); }
        const std::vector<TriangleShape> &triangles() const { return triangles_; }

        /// A lower bound on the distance from q to the mesh: the voxel's bound inside the field,
        /// the distance to the mesh's bounding box outside it (and the larger of both inside).
        double clearanceBound(const Vec3 &q) const
        {
            const double box = (lo_ - q).cwiseMax(q - hi_).cwiseMax(0.0).norm();
            std::size_t v;
            if (!voxelOf(q, v))
                return box;
            // q may lie a rounding outside the voxel its index names
            const double allowance = 1e-9 * (1.0 + q.cwiseAbs().maxCoeff());
            return std::max(box, static_cast<double>(bound_[v]) - allowance);
        }

        /// Calls visit(triangle) once for every triangle marked in a voxel that the box [lo, hi]
        /// overlaps (so every triangle with a point in the box), until visit returns false.
        template <class Visit>
        void forEachTriangleIn(const Vec3 &lo, const Vec3 &hi, Visit &&visit) const
        {
            const double grow = 1e-9 * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()));
            if ((lo.array() - grow > hi_.array()).any() || (hi.array() + grow < lo_.array()).any())
                return;
            std::array<std::size_t, 3> from, to;
            for (int i = 0; i < 3; ++i)
            {
                from[i] = cellBelow(lo[i] - grow, i);
                to[i] = cellBelow(hi[i] + grow, i);
            }
            // A triangle met in several voxels is visited once: seen[t] holds the number of the
            // last query (of this thread) that visited t.
            thread_local std::vector<std::uint32_t> seen;
            thread_local std::uint32_t query = 0;
            if (seen.size() < triangles_.size())
                seen.resize(triangles_.size(), 0);
            if (++query == 0)
            {
                std::fill(seen.begin(), seen.end(), 0);
                query = 1;
            }
            for (std::size_t z = from[2]; z <= to[2]; ++z)
                for (std::size_t y = from[1]; y <= to[1]; ++y)
                {
                    const std::size_t row = n_[0] * (y + n_[1] * z);
                    for (std::size_t m = start_[row + from[0]]; m < start_[row + to[0] + 1]; ++m)
                    {
                        const std::uint32_t t = members_[m];
                        if (seen[t] == query)
                            continue;
                        seen[t] = query;
                        if (!visit(triangles_[t]))
                            return;
                    }
                }
        }

    private:
        /// The voxel index along axis i of coordinate x, clamped to the field.
        std::size_t cellBelow(double x, int i) const
        {
            const double c = std::floor((x - origin_[i]) / res_);
            if (!(c > 0.0))
                return 0;
            return std::min(n_[i] - 1, static_cast<std::size_t>(c));
        }

        bool voxelOf(const Vec3 &q, std::size_t &v) const
        {
            std::size_t idx[3];
            for (int i = 0; i < 3; ++i)
            {
                const double c = std::floor((q[i] - origin_[i]) / res_);
                if (!(c >= 0.0) || !(c < static_cast<double>(n_[i])))
                    return false;
                idx[i] = static_cast<std::size_t>(c);
            }
            v = idx[0] + n_[0] * (idx[1] + n_[1] * idx[2]);
            return true;
        }

        std::vector<TriangleShape> triangles_;
        Vec3 lo_, hi_, origin_;
        double res_ = 0.0;
        std::array<std::size_t, 3> n_{};
        std::vector<std::uint32_t> start_, members_;
        std::vector<float> bound_;
    };
}  // namespace flatlattice::detail
