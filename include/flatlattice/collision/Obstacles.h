/// @file Obstacles.h
/// @brief The small interface every obstacle representation implements (the "environment" of
/// the authors' search / environment / workspace split).
#pragma once

#include "flatlattice/collision/Body.h"

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace flatlattice
{
    /// @brief Obstacles the body must not touch.
    ///
    /// Implementations are immutable once built: every const query may run concurrently from any
    /// number of threads.
    class Obstacles
    {
    public:
        virtual ~Obstacles() = default;

        /// True when some obstacle lies within `margin` (>= 0, metres) of the body at the pose;
        /// with margin 0, when the closed body touches an obstacle.
        virtual bool collides(const EllipsoidBody &body, const BodyPose &pose, double margin = 0.0) const = 0;

        /// A lower bound on the distance from the point q to the nearest obstacle (0 when it cannot
        /// tell, +infinity when there are no obstacles). Used to skip exact tests far from
        /// everything; must never exceed the true distance.
        virtual double clearanceBound(const Vec3 &q) const = 0;

        /// Distance from the body at the pose to the nearest obstacle (0 when they touch;
        /// +infinity when there are no obstacles). Implementations that cannot compute it return
        /// a lower bound and say so in hasExactDistance().
        virtual double distance(const EllipsoidBody &body, const BodyPose &pose) const = 0;
        virtual bool hasExactDistance() const { return true; }

        /// One line for logs, e.g. "point cloud of 290725 points".
        virtual std::string describe() const = 0;
    };

    using ObstaclesPtr = std::shared_ptr<const Obstacles>;

    /// @brief Several obstacle sets as one (e.g. a point cloud and a few boxes of a scene).
    class ObstacleGroup : public Obstacles
    {
    public:
        ObstacleGroup() = default;
        explicit ObstacleGroup(std::vector<ObstaclesPtr> members);
        /// @throws std::invalid_argument for a null member
        void add(ObstaclesPtr member);
        const std::vector<ObstaclesPtr> &members() const { return members_; }

        bool collides(const EllipsoidBody &body, const BodyPose &pose, double margin = 0.0) const override;
        double clearanceBound(const Vec3 &q) const override;
        double distance(const EllipsoidBody &body, const BodyPose &pose) const override;
        bool hasExactDistance() const override;
        std::string describe() const override;

    private:
        std::vector<ObstaclesPtr> members_;
    };

    constexpr double kInfiniteClearance = std::numeric_limits<double>::infinity();
}  // namespace flatlattice
