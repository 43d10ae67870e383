#include "MotionMetrics.h"

#include "core/Validate.h"
#include "flatlattice/collision/PointCloudObstacles.h"
#include "flatlattice/core/Flatness.h"

#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace flatlattice
{
    namespace
    {
        /// Adds the point clouds of `obstacles` (a group is searched recursively) to `points`,
        /// every other set to `others`.
        void split(const ObstaclesPtr &obstacles, std::vector<Vec3> &points, std::vector<ObstaclesPtr> &others)
        {
            if (!obstacles)
                return;
            if (const auto *group = dynamic_cast<const ObstacleGroup *>(obstacles.get()))
            {
                for (const ObstaclesPtr &member : group->members())
                    split(member, points, others);
            }
            else if (const auto *cloud = dynamic_cast<const PointCloudObstacles *>(obstacles.get()))
                points.insert(points.end(), cloud->points().begin(), cloud->points().end());
            else
                others.push_back(obstacles);
        }
    }  // namespace

    DenseMotionOracle::DenseMotionOracle(std::optional<CompoundBody> body, ObstaclesPtr obstacles,
                                         std::shared_ptr<const OccupancyGrid> grid, double dt, double planeHeight)
      : body_(std::move(body))
      , grid_(std::move(grid))
      , dt_(detail::requirePositive("oracle time step", dt))
      , planeHeight_(detail::requireFinite("plane height", planeHeight))
    {
        if (!body_ && !grid_)
            throw std::invalid_argument("flatlattice: DenseMotionOracle needs a body or an occupancy grid");
        split(obstacles, points_, others_);
        std::sort(points_.begin(), points_.end(), [](const Vec3 &a, const Vec3 &b) { return a.x() < b.x(); });
    }

    bool DenseMotionOracle::contact(const Vec3 &position, const Vec3 &acceleration, bool tilted, double yaw) const
    {
        if (grid_ && grid_->blocked(position))
            return true;
        if (!body_)
            return false;
        // every part at its own pose: the body's rotation from the acceleration and the yaw
        const Eigen::Matrix3d R = CompoundBody::rotation(acceleration, tilted, yaw);
        const double reach = body_->reach();
        auto first = std::lower_bound(points_.begin(), points_.end(), position.x() - reach,
                                      [](const Vec3 &q, double x) { return q.x() < x; });
        for (auto it = first; it != points_.end() && it->x() <= position.x() + reach; ++it)
            if (body_->contains(position, R, *it))
                return true;
        for (const ObstaclesPtr &set : others_)
            for (std::size_t i = 0; i < body_->parts().size(); ++i)
                if (set->collides(body_->parts()[i].shape, body_->partPose(i, position, R), 0.0))
                    return true;
        return false;
    }

    double DenseMotionOracle::firstContact(const Trajectory &trajectory) const
    {
        const double T = trajectory.duration();
        const bool tilted = trajectory.order() >= 2;
        const auto steps = static_cast<std::size_t>(std::floor(T / dt_));
        for (std::size_t i = 0; i <= steps + 1; ++i)
        {
            const double t = i <= steps ? std::min(T, static_cast<double>(i) * dt_) : T;
            const FlatState s = trajectory.evaluate(t);
            Vec3 p = s.p();
            if (trajectory.dim() == 2)
                p.z() = planeHeight_;
            if (contact(p, tilted ? s.a() : Vec3::Zero(), tilted, s.yaw))
                return t;
        }
        return -1.0;
    }

    MotionMetrics measureMotion(const Trajectory &trajectory, const DenseMotionOracle &oracle, const FlatLimits &limits,
                                LimitNorm norm, const Vec3 &low, const Vec3 &high)
    {
        MotionMetrics m;
        m.duration = trajectory.duration();
        m.controlEffort = trajectory.controlEffort();
        m.maxSpeed = trajectory.empty() ? 0.0 : trajectory.maxMagnitude(1, LimitNorm::Euclidean);
        if (trajectory.order() >= 2)
            for (const TrajectorySample &s : trajectory.sample(oracle.timeStep()))
                m.maxTilt = std::max(m.maxTilt, Flatness::tilt(s.state.a()));
        m.collisionFree = oracle.collisionFree(trajectory);

        const double limit[4] = {0.0, limits.velocity, limits.acceleration, limits.jerk};
        const unsigned int top = std::min(trajectory.order(), 3u);
        bool ok = true;
        const unsigned int dim = trajectory.dim();
        auto inside = [&](const Vec3 &lo, const Vec3 &hi)
        {
            for (unsigned int i = 0; i < dim; ++i)
                if (!(lo[i] >= low[i] - 1e-9 * (1.0 + std::abs(low[i])) &&
                      hi[i] <= high[i] + 1e-9 * (1.0 + std::abs(high[i]))))
                    return false;
            return true;
        };
        ok = inside(trajectory.start().p(), trajectory.start().p());
        for (const Primitive &primitive : trajectory.primitives())
        {
            Vec3 lo, hi;
            primitive.range(0, lo, hi);
            ok = ok && inside(lo, hi);
        }
        if (!trajectory.empty())
            for (unsigned int d = 1; d <= top; ++d)
                ok = ok && trajectory.maxMagnitude(d, norm) <= limit[d] * (1.0 + 1e-9);
        m.limitsRespected = ok;
        return m;
    }

    SampledFlight sampleFlight(const Trajectory &trajectory, double dt, double headingMinSpeed)
    {
        constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;
        SampledFlight out;
        out.minThrust = std::numeric_limits<double>::infinity();
        const std::vector<TrajectorySample> samples = trajectory.sample(dt);
        std::size_t last = 0;  // the sample the yaw's next difference starts from
        for (std::size_t i = 0; i < samples.size(); ++i)
        {
            const TrajectorySample &s = samples[i];
            // differences over at least half a step: the end's sample may follow the last step's by
            // a rounding of the duration, over which one ulp of yaw would be a large rate
            if (i > 0 && s.t - samples[last].t >= 0.5 * dt)
            {
                out.maxYawRate = std::max(out.maxYawRate, std::abs(wrapAngle(s.state.yaw - samples[last].state.yaw)) /
                                                              (s.t - samples[last].t));
                last = i;
            }
            const Vec3 v = s.state.v();
            if (std::hypot(v.x(), v.y()) > headingMinSpeed)
            {
                const double c = std::cos(s.state.yaw), n = std::sin(s.state.yaw);
                out.maxHeadingErrorDeg =
                    std::max(out.maxHeadingErrorDeg,
                             std::atan2(std::abs(c * v.y() - n * v.x()), c * v.x() + n * v.y()) * kDegreesPerRadian);
            }
            const Vec3 n = s.state.a() + Vec3(0, 0, kGravity);
            const double f = n.norm();
            out.minThrust = std::min(out.minThrust, f);
            out.maxThrust = std::max(out.maxThrust, f);
            out.maxTiltDeg = std::max(out.maxTiltDeg, std::acos(std::clamp(n.z() / f, -1.0, 1.0)) * kDegreesPerRadian);
            if (trajectory.order() >= 3)
            {
                const Vec3 z = n / f, j = s.state.j();
                out.maxBodyRate = std::max(out.maxBodyRate, (j - j.dot(z) * z).norm() / f);
            }
        }
        return out;
    }
}  // namespace flatlattice
