#include "flatlattice/collision/Obstacles.h"

#include <algorithm>
#include <stdexcept>

namespace flatlattice
{
    ObstacleGroup::ObstacleGroup(std::vector<ObstaclesPtr> members)
    {
        for (auto &m : members)
            add(std::move(m));
    }

    void ObstacleGroup::add(ObstaclesPtr member)
    {
        if (!member)
            throw std::invalid_argument("flatlattice: ObstacleGroup::add got a null obstacle set");
        members_.push_back(std::move(member));
    }

    bool ObstacleGroup::collides(const EllipsoidBody &body, const BodyPose &pose, double margin) const
    {
        return std::any_of(members_.begin(), members_.end(),
                           [&](const ObstaclesPtr &m) { return m->collides(body, pose, margin); });
    }

    double ObstacleGroup::clearanceBound(const Vec3 &q) const
    {
        double bound = kInfiniteClearance;
        for (const auto &m : members_)
            bound = std::min(bound, m->clearanceBound(q));
        return bound;
    }

    double ObstacleGroup::distance(const EllipsoidBody &body, const BodyPose &pose) const
    {
        double d = kInfiniteClearance;
        for (const auto &m : members_)
            d = std::min(d, m->distance(body, pose));
        return d;
    }

    bool ObstacleGroup::hasExactDistance() const
    {
        return std::all_of(members_.begin(), members_.end(),
                           [](const ObstaclesPtr &m) { return m->hasExactDistance(); });
    }

    std::string ObstacleGroup::describe() const
    {
        std::string s = "group of " + std::to_string(members_.size()) + " obstacle sets";
        for (const auto &m : members_)
            s += "; " + m->describe();
        return s;
    }
}  // namespace flatlattice
