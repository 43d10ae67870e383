#include "flatlattice/collision/PointCloudObstacles.h"

#include "collision/DistanceTransform.h"
#include "collision/NearTest.h"
#include "core/Validate.h"

#include <ompl/util/Console.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        /// nanoflann's dataset adaptor over the points.
        struct CloudAdaptor
        {
            const std::vector<Vec3> *points;
            std::size_t kdtree_get_point_count() const { return points->size(); }
            double kdtree_get_pt(std::size_t i, std::size_t axis) const { return (*points)[i][static_cast<int>(axis)]; }
            template <class Box>
            bool kdtree_get_bbox(Box & /*box*/) const
            {
                return false;
            }
        };

        using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                                           CloudAdaptor, 3, std::size_t>;

        /// Points per KD-tree leaf (nanoflann's default; measured no better at 5 or 20 here).
        constexpr std::size_t kLeafSize = 10;

        /// Stops the radius search at the first point near the body.
        class FirstHit
        {
        public:
            FirstHit(const EllipsoidBody &body, const BodyPose &pose, double margin, const std::vector<Vec3> &points)
              : near_(body, pose, margin), points_(points)
            {
                const double r = body.reach() + margin;
                radius2_ = r * r;
            }
            void init() {}
            void clear() {}
            std::size_t size() const { return hit_ ? 1 : 0; }
            bool full() const { return true; }
            double worstDist() const { return radius2_; }
            bool addPoint(double /*dist2*/, std::size_t index)
            {
                hit_ = near_(points_[index]);
                return !hit_;
            }
            bool hit() const { return hit_; }

        private:
            NearTest near_;
            const std::vector<Vec3> &points_;
            double radius2_;
            bool hit_ = false;
        };

        /// Keeps the nearest point to the body; shrinks the search ball as it finds closer ones.
        class NearestToBody
        {
        public:
            NearestToBody(const EllipsoidBody &body, const BodyPose &pose, const std::vector<Vec3> &points,
                          double initial)
              : body_(body), pose_(pose), points_(points), best_(initial)
            {
            }
            void init() {}
            void clear() {}
            std::size_t size() const { return 1; }
            bool full() const { return true; }
            double worstDist() const
            {
                const double r = best_ + body_.reach();
                return r * r;
            }
            bool addPoint(double /*dist2*/, std::size_t index)
            {
                best_ = std::min(best_, body_.distance(pose_, points_[index]));
                return best_ > 0.0;
            }
            double best() const { return best_; }

        private:
            const EllipsoidBody &body_;
            const BodyPose &pose_;
            const std::vector<Vec3> &points_;
            double best_;
        };

        /// Largest float not above x (x >= 0).
        float floatBelow(double x)
        {
            float f = static_cast<float>(x);
            if (static_cast<double>(f) > x)
                f = std::nextafter(f, 0.0f);
            return f;
        }
    }  // namespace

    struct PointCloudObstacles::Impl
    {
        CloudAdaptor adaptor;
        std::unique_ptr<KdTree> tree;
        Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the cloud's bounding box
        // distance field
        double resolution = 0.0;
        Vec3 origin = Vec3::Zero();
        std::array<std::size_t, 3> n{{0, 0, 0}};
        Vec3 cells = Vec3::Zero();  // n as doubles
        double inverseResolution = 0.0;
        std::vector<float> bound;  // clearance lower bound per voxel, metres
        // points sorted by voxel: those of voxel i are bucketPoints[bucketStart[i] .. bucketStart[i + 1])
        bool buckets = false;
        std::vector<std::uint32_t> bucketStart;
        std::vector<Vec3> bucketPoints;

        std::size_t cellOf(const Vec3 &p) const
        {
            std::size_t idx = 0, stride = 1;
            for (int i = 0; i < 3; ++i)
            {
                const auto c = std::min(n[i] - 1, static_cast<std::size_t>((p[i] - origin[i]) / resolution));
                idx += c * stride;
                stride *= n[i];
            }
            return idx;
        }

        bool collidesBuckets(const EllipsoidBody &body, const BodyPose &pose, double margin) const;

        double boxDistance(const Vec3 &q) const { return (lo - q).cwiseMax(q - hi).cwiseMax(0.0).norm(); }

        void buildField(const std::vector<Vec3> &points, const PointCloudSettings &settings);
    };

    void PointCloudObstacles::Impl::buildField(const std::vector<Vec3> &points, const PointCloudSettings &settings)
    {
        resolution = settings.distanceFieldResolution;
        const Vec3 extent = (hi - lo).array() + 2.0 * settings.distanceFieldPadding;
        auto voxels = [&](double res)
        {
            double total = 1.0;
            for (int i = 0; i < 3; ++i)
                total *= std::max(1.0, std::ceil(extent[i] / res));
            return total;
        };
        for (int i = 0; i < 3; ++i)
            if (!std::isfinite(extent[i]))
            {
                std::ostringstream msg;
                msg << "flatlattice: the point cloud's extent along axis " << i << " overflows (from " << lo[i]
                    << " to " << hi[i] << ")";
                throw std::invalid_argument(msg.str());
            }
        const double perPoint =
            static_cast<double>(settings.distanceFieldVoxelsPerPoint) * static_cast<double>(points.size());
        const double maxVoxels =
            std::min(static_cast<double>(settings.maxDistanceFieldVoxels), std::max(double(1 << 20), perPoint));
        if (voxels(resolution) > maxVoxels)
        {
            // no axis may have more voxels than the whole field (a long thin cloud), then shrink
            // the count by its cube root until it fits: the loop grows the resolution each time
            double coarser = std::max(resolution, extent.maxCoeff() / maxVoxels);
            while (voxels(coarser) > maxVoxels)
                coarser *= 1.01 * std::cbrt(voxels(coarser) / maxVoxels);
            OMPL_INFORM("PointCloudObstacles: distance field coarsened from %g m to %g m to stay within %.0f voxels",
                        resolution, coarser, maxVoxels);
            resolution = coarser;
        }
        origin = lo.array() - settings.distanceFieldPadding;
        for (int i = 0; i < 3; ++i)
        {
            n[i] = static_cast<std::size_t>(std::max(1.0, std::ceil(extent[i] / resolution)));
            cells[i] = static_cast<double>(n[i]);
        }
        inverseResolution = 1.0 / resolution;
        const std::size_t total = n[0] * n[1] * n[2];
        std::vector<double> d(total, detail::kFarCells);
        for (const Vec3 &p : points)
            d[cellOf(p)] = 0.0;
        buckets = settings.voxelBuckets && points.size() < std::numeric_limits<std::uint32_t>::max();
        if (buckets)
        {
            // counting sort of the points by voxel
            bucketStart.assign(total + 1, 0);
            for (const Vec3 &p : points)
                ++bucketStart[cellOf(p) + 1];
            for (std::size_t i = 0; i < total; ++i)
                bucketStart[i + 1] += bucketStart[i];
            std::vector<std::uint32_t> next(bucketStart.begin(), bucketStart.end() - 1);
            bucketPoints.resize(points.size());
            for (const Vec3 &p : points)
                bucketPoints[next[cellOf(p)]++] = p;
        }
        detail::squaredBoxGapTransform(d, n);
        bound.resize(total);
        for (std::size_t i = 0; i < total; ++i)
            bound[i] = floatBelow(std::sqrt(d[i]) * resolution);
    }

    PointCloudObstacles::PointCloudObstacles(std::vector<Vec3> points, const PointCloudSettings &settings)
      : points_(std::move(points)), impl_(std::make_unique<Impl>())
    {
        if (!std::isfinite(settings.distanceFieldResolution) || settings.distanceFieldResolution < 0.0)
            detail::fail("PointCloudSettings::distanceFieldResolution", "finite and >= 0",
                         settings.distanceFieldResolution);
        detail::requireNonNegative("PointCloudSettings::distanceFieldPadding", settings.distanceFieldPadding);
        if (settings.maxDistanceFieldVoxels == 0)
            throw std::invalid_argument("flatlattice: PointCloudSettings::maxDistanceFieldVoxels must be > 0");
        if (settings.distanceFieldVoxelsPerPoint == 0)
            throw std::invalid_argument("flatlattice: PointCloudSettings::distanceFieldVoxelsPerPoint must be > 0");
        for (std::size_t i = 0; i < points_.size(); ++i)
            if (!points_[i].allFinite())
            {
                std::ostringstream msg;
                msg << "flatlattice: point cloud point " << i << " is not finite (" << points_[i].transpose() << ")";
                throw std::invalid_argument(msg.str());
            }
        impl_->adaptor.points = &points_;
        if (points_.empty())
        {
            OMPL_INFORM("PointCloudObstacles: the point cloud is empty; everything is free");
            return;
        }
        impl_->lo = impl_->hi = points_.front();
        for (const Vec3 &p : points_)
        {
            impl_->lo = impl_->lo.cwiseMin(p);
            impl_->hi = impl_->hi.cwiseMax(p);
        }
        impl_->tree = std::make_unique<KdTree>(3, impl_->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
        if (settings.distanceFieldResolution > 0.0)
            impl_->buildField(points_, settings);
    }

    PointCloudObstacles::~PointCloudObstacles() = default;

    double PointCloudObstacles::distanceFieldResolution() const
    {
        return impl_->resolution;
    }

    std::size_t PointCloudObstacles::distanceFieldVoxels() const
    {
        return impl_->bound.size();
    }

    double PointCloudObstacles::clearanceBound(const Vec3 &q) const
    {
        if (points_.empty())
            return kInfiniteClearance;
        const Impl &m = *impl_;
        if (m.bound.empty())
        {
            std::size_t index = 0;
            double dist2 = 0.0;
            m.tree->knnSearch(q.data(), 1, &index, &dist2);
            return std::sqrt(dist2);
        }
        std::size_t idx = 0, stride = 1;
        for (int i = 0; i < 3; ++i)
        {
            const double c = (q[i] - m.origin[i]) * m.inverseResolution;
            if (!(c >= 0.0 && c < m.cells[i]))
                return m.boxDistance(q);                  // outside the field (or NaN: 0 from boxDistance's max)
            idx += static_cast<std::size_t>(c) * stride;  // truncation is floor for c >= 0
            stride *= m.n[i];
        }
        return static_cast<double>(m.bound[idx]);
    }

    bool PointCloudObstacles::collides(const EllipsoidBody &body, const BodyPose &pose, double margin) const
    {
        if (points_.empty())
            return false;
        const double reach = body.reach() + margin;
        if (!impl_->bound.empty() && clearanceBound(pose.position) > reach)
            return false;
        if (impl_->boxDistance(pose.position) > reach)
            return false;
        if (impl_->buckets)
            return impl_->collidesBuckets(body, pose, margin);
        FirstHit hit(body, pose, margin, points_);
        impl_->tree->findNeighbors(hit, pose.position.data(), nanoflann::SearchParams());
        return hit.hit();
    }

    bool PointCloudObstacles::Impl::collidesBuckets(const EllipsoidBody &body, const BodyPose &pose,
                                                    double margin) const
    {
        const Vec3 half = body.halfExtents(pose.zAxis).array() + margin;
        std::array<std::size_t, 3> from{}, to{};
        for (int i = 0; i < 3; ++i)
        {
            const double a = std::floor((pose.position[i] - half[i] - origin[i]) / resolution);
            const double b = std::floor((pose.position[i] + half[i] - origin[i]) / resolution);
            const double last = static_cast<double>(n[i] - 1);
            if (b < 0.0 || a > last)
                return false;  // the box misses the field, which holds every point
            from[i] = static_cast<std::size_t>(std::max(0.0, a));
            to[i] = static_cast<std::size_t>(std::min(last, b));
        }
        const NearTest near(body, pose, margin);
        for (std::size_t z = from[2]; z <= to[2]; ++z)
            for (std::size_t y = from[1]; y <= to[1]; ++y)
            {
                const std::size_t row = (z * n[1] + y) * n[0];
                const std::uint32_t begin = bucketStart[row + from[0]], end = bucketStart[row + to[0] + 1];
                for (std::uint32_t k = begin; k < end; ++k)
                    if (near(bucketPoints[k]))
                        return true;
            }
        return false;
    }

    double PointCloudObstacles::distance(const EllipsoidBody &body, const BodyPose &pose) const
    {
        if (points_.empty())
            return kInfiniteClearance;
        std::size_t index = 0;
        double dist2 = 0.0;
        impl_->tree->knnSearch(pose.position.data(), 1, &index, &dist2);
        // Any point nearer the body than the centre's nearest point lies within best + reach of the centre.
        NearestToBody nearest(body, pose, points_, body.distance(pose, points_[index]));
        if (nearest.best() > 0.0)
            impl_->tree->findNeighbors(nearest, pose.position.data(), nanoflann::SearchParams());
        return nearest.best();
    }

    std::string PointCloudObstacles::describe() const
    {
        std::ostringstream s;
        s << "point cloud of " << points_.size() << " points";
        if (!impl_->bound.empty())
            s << ", distance field " << impl_->n[0] << " x " << impl_->n[1] << " x " << impl_->n[2] << " at "
              << impl_->resolution << " m";
        return s.str();
    }
}  // namespace flatlattice
