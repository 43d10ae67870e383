#include "flatlattice/PointCloudObstacles.h"

#include "Validate.h"

#include <ompl/util/Console.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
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
        /// Squared voxel distance standing for "no point in this row yet" in the transform.
        constexpr double kFar = 1e30;
        /// Half the diagonal of a unit voxel, doubled: the slack of the field's bound, in voxels.
        const double kVoxelSlack = std::sqrt(3.0);

        /// Stops the radius search at the first point near the body.
        class FirstHit
        {
        public:
            FirstHit(const EllipsoidBody &body, const BodyPose &pose, double margin, const std::vector<Vec3> &points)
              : body_(body), pose_(pose), margin_(margin), points_(points)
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
                hit_ = body_.near(pose_, points_[index], margin_);
                return !hit_;
            }
            bool hit() const { return hit_; }

        private:
            const EllipsoidBody &body_;
            const BodyPose &pose_;
            double margin_;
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

        /// Squared distance transform of one row (Felzenszwalb and Huttenlocher): out[q] =
        /// min_p (q - p)^2 + f[p]. v, z are scratch of size n and n + 1.
        void transformRow(const double *f, std::size_t n, double *out, std::size_t *v, double *z)
        {
            std::size_t k = 0;
            v[0] = 0;
            z[0] = -std::numeric_limits<double>::infinity();
            z[1] = std::numeric_limits<double>::infinity();
            auto intersection = [&](std::size_t q, std::size_t p)
            {
                const double dq = static_cast<double>(q), dp = static_cast<double>(p);
                return ((f[q] + dq * dq) - (f[p] + dp * dp)) / (2.0 * dq - 2.0 * dp);
            };
            for (std::size_t q = 1; q < n; ++q)
            {
                double s = intersection(q, v[k]);
                while (s <= z[k])  // z[0] = -infinity ends the loop at k = 0
                {
                    --k;
                    s = intersection(q, v[k]);
                }
                ++k;
                v[k] = q;
                z[k] = s;
                z[k + 1] = std::numeric_limits<double>::infinity();
            }
            k = 0;
            for (std::size_t q = 0; q < n; ++q)
            {
                while (z[k + 1] < static_cast<double>(q))
                    ++k;
                const double d = static_cast<double>(q) - static_cast<double>(v[k]);
                out[q] = d * d + f[v[k]];
            }
        }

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
        std::vector<float> bound;  // clearance lower bound per voxel, metres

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
        if (voxels(resolution) > static_cast<double>(settings.maxDistanceFieldVoxels))
        {
            const double coarser =
                resolution * std::cbrt(voxels(resolution) / static_cast<double>(settings.maxDistanceFieldVoxels)) *
                1.01;
            OMPL_INFORM("PointCloudObstacles: distance field coarsened from %g m to %g m to stay within %zu voxels",
                        resolution, coarser, settings.maxDistanceFieldVoxels);
            resolution = coarser;
        }
        origin = lo.array() - settings.distanceFieldPadding;
        for (int i = 0; i < 3; ++i)
            n[i] = static_cast<std::size_t>(std::max(1.0, std::ceil(extent[i] / resolution)));
        const std::size_t total = n[0] * n[1] * n[2];
        std::vector<double> d(total, kFar);
        for (const Vec3 &p : points)
        {
            std::size_t idx = 0, stride = 1;
            for (int i = 0; i < 3; ++i)
            {
                const auto c = std::min(n[i] - 1, static_cast<std::size_t>((p[i] - origin[i]) / resolution));
                idx += c * stride;
                stride *= n[i];
            }
            d[idx] = 0.0;
        }
        // Separable transform along x, y, z in turn.
        const std::size_t longest = std::max({n[0], n[1], n[2]});
        std::vector<double> f(longest), out(longest), z(longest + 1);
        std::vector<std::size_t> v(longest);
        const std::array<std::size_t, 3> stride{{1, n[0], n[0] * n[1]}};
        for (int axis = 0; axis < 3; ++axis)
        {
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            for (std::size_t i1 = 0; i1 < n[a1]; ++i1)
                for (std::size_t i2 = 0; i2 < n[a2]; ++i2)
                {
                    const std::size_t base = i1 * stride[a1] + i2 * stride[a2];
                    for (std::size_t q = 0; q < n[axis]; ++q)
                        f[q] = d[base + q * stride[axis]];
                    transformRow(f.data(), n[axis], out.data(), v.data(), z.data());
                    for (std::size_t q = 0; q < n[axis]; ++q)
                        d[base + q * stride[axis]] = out[q];
                }
        }
        bound.resize(total);
        for (std::size_t i = 0; i < total; ++i)
            bound[i] = floatBelow(std::max(0.0, (std::sqrt(d[i]) - kVoxelSlack) * resolution));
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
            const double c = std::floor((q[i] - m.origin[i]) / m.resolution);
            if (!(c >= 0.0 && c < static_cast<double>(m.n[i])))
                return m.boxDistance(q);  // outside the field (or NaN: 0 from boxDistance's max)
            idx += static_cast<std::size_t>(c) * stride;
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
        FirstHit hit(body, pose, margin, points_);
        impl_->tree->findNeighbors(hit, pose.position.data(), nanoflann::SearchParams());
        return hit.hit();
    }

    bool PointCloudObstacles::collidesBruteForce(const EllipsoidBody &body, const BodyPose &pose, double margin) const
    {
        return std::any_of(points_.begin(), points_.end(), [&](const Vec3 &q) { return body.near(pose, q, margin); });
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
