#include "flatlattice/ompl/OmplPaths.h"

#include "core/Validate.h"
#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/FlatStateSpace.h"

#include <ompl/control/SpaceInformation.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace flatlattice
{
    Trajectory trajectoryOfControlPath(const oc::PathControl &path)
    {
        if (path.getStateCount() == 0)
            throw std::invalid_argument("flatlattice: trajectoryOfControlPath: the path is empty");
        const auto *si = dynamic_cast<const oc::SpaceInformation *>(path.getSpaceInformation().get());
        if (si == nullptr)
            throw std::invalid_argument(
                "flatlattice: trajectoryOfControlPath: the path has no control SpaceInformation");
        const auto *space = dynamic_cast<const FlatStateSpace *>(si->getStateSpace().get());
        const auto *cspace = dynamic_cast<const oc::RealVectorControlSpace *>(si->getControlSpace().get());
        const bool yawRate = controlsYawRate(*si);
        if (space == nullptr || cspace == nullptr ||
            (cspace->getDimension() != space->getSpatialDimension() && !yawRate))
            throw std::invalid_argument(
                "flatlattice: trajectoryOfControlPath: needs a FlatStateSpace with a RealVectorControlSpace "
                "of its spatial dimension (and the yaw rate)");
        const unsigned int dim = space->getSpatialDimension(), order = space->getOrder();
        Trajectory trajectory(dim, order, space->getFlatState(path.getState(0)));
        for (std::size_t i = 0; i < path.getControlCount(); ++i)
        {
            const double *values = path.getControl(i)->as<oc::RealVectorControlSpace::ControlType>()->values;
            Vec3 u = Vec3::Zero();
            for (unsigned int k = 0; k < dim; ++k)
                u[k] = values[k];
            trajectory.append(u, path.getControlDuration(i), yawRate ? values[dim] : 0.0);
            const FlatState expected = space->getFlatState(path.getState(i + 1));
            const FlatState reached = trajectory.end();
            bool where = std::abs(wrapAngle(expected.yaw - reached.yaw)) <= 1e-6;
            for (unsigned int m = 0; m < order; ++m)
                where = where && (expected.d[m] - reached.d[m]).norm() <= 1e-6 * (1.0 + expected.d[m].norm());
            if (!where)
                throw std::invalid_argument("flatlattice: trajectoryOfControlPath: state " + std::to_string(i + 1) +
                                            " of the path is not where control " + std::to_string(i) +
                                            " leads (not a FlatStatePropagator path)");
        }
        return trajectory;
    }

    Trajectory trajectoryOfGeometricPath(const ompl::geometric::PathGeometric &path, double speed)
    {
        detail::requirePositive("speed", speed);
        if (path.getStateCount() == 0)
            throw std::invalid_argument("flatlattice: trajectoryOfGeometricPath: the path is empty");
        const ob::StateSpace *space = path.getSpaceInformation()->getStateSpace().get();
        const unsigned int dim = flatDimensionOf(space);
        FlatState start = readFlatState(space, path.getState(0));
        for (unsigned int m = 1; m < kMaxOrder; ++m)
            start.d[m].setZero();
        Trajectory trajectory(dim, 1, start);
        for (std::size_t i = 1; i < path.getStateCount(); ++i)
        {
            const FlatState target = readFlatState(space, path.getState(i));
            const Vec3 step = target.p() - trajectory.end().p();
            const double length = step.norm();
            // the yaw turns along each segment by the shorter arc, as the state space interpolates
            const double turn = wrapAngle(target.yaw - trajectory.end().yaw);
            if (length > 0.0)
                trajectory.append(step * (speed / length), length / speed, turn * speed / length);
            else if (turn != 0.0)
                throw std::invalid_argument("flatlattice: trajectoryOfGeometricPath: states " + std::to_string(i - 1) +
                                            " and " + std::to_string(i) +
                                            " turn the yaw in place (no timing at a speed gives that turn)");
        }
        return trajectory;
    }
    namespace
    {
        /// A duration is a whole number of propagation steps when it is within this relative
        /// tolerance of one.
        constexpr double kStepMultipleTolerance = 1e-9;
    }  // namespace

    ompl::geometric::PathGeometric toPathGeometric(const Trajectory &trajectory,
                                                   const ompl::base::SpaceInformationPtr &si, double dt)
    {
        detail::requirePositive("dt", dt);
        const ompl::base::StateSpace *space = si->getStateSpace().get();
        if (flatDimensionOf(space) != trajectory.dim())
            throw std::invalid_argument("flatlattice: state space '" + space->getName() + "' does not hold " +
                                        std::to_string(trajectory.dim()) + "-D flat states");
        ompl::geometric::PathGeometric path(si);
        ompl::base::State *state = si->allocState();
        auto add = [&](const FlatState &s)
        {
            writeFlatState(space, s, state);
            path.append(state);
        };
        add(trajectory.start());
        for (std::size_t i = 0; i < trajectory.primitives().size(); ++i)
        {
            const Primitive &p = trajectory.primitives()[i];
            const auto steps = static_cast<std::size_t>(std::ceil(p.duration() / dt));
            for (std::size_t s = 1; s <= steps; ++s)
                add(p.evaluate(p.duration() * static_cast<double>(s) / static_cast<double>(steps)));
        }
        si->freeState(state);
        return path;
    }

    ompl::control::PathControl toPathControl(const Trajectory &trajectory, const ompl::control::SpaceInformationPtr &si)
    {
        const ompl::base::StateSpace *space = si->getStateSpace().get();
        if (flatDimensionOf(space) != trajectory.dim())
            throw std::invalid_argument("flatlattice: state space '" + space->getName() + "' does not hold " +
                                        std::to_string(trajectory.dim()) + "-D flat states");
        const auto *cspace = dynamic_cast<const ompl::control::RealVectorControlSpace *>(si->getControlSpace().get());
        const bool yawRate = controlsYawRate(*si);
        if (cspace == nullptr || (cspace->getDimension() != trajectory.dim() && !yawRate))
            throw std::invalid_argument("flatlattice: control space '" + si->getControlSpace()->getName() +
                                        "' is not a RealVectorControlSpace of dimension " +
                                        std::to_string(trajectory.dim()));
        if (trajectory.maxYawRate() > 0.0 && !yawRate)
            throw std::invalid_argument(
                "flatlattice: toPathControl: the trajectory turns its yaw, which the "
                "controls (the position's input, no yaw rate) cannot hold");
        const double step = si->getPropagationStepSize();
        ompl::control::PathControl path(si);
        ompl::base::State *state = si->allocState();
        ompl::control::Control *control = si->allocControl();
        writeFlatState(space, trajectory.start(), state);
        path.append(state);
        for (std::size_t i = 0; i < trajectory.primitives().size(); ++i)
        {
            const Primitive &p = trajectory.primitives()[i];
            const double steps = std::round(p.duration() / step);
            if (steps < 1.0 || std::abs(steps * step - p.duration()) > kStepMultipleTolerance * p.duration())
            {
                si->freeState(state);
                si->freeControl(control);
                std::ostringstream msg;
                msg.precision(17);
                msg << "flatlattice: primitive " << i << " lasts " << p.duration()
                    << " s, not a whole multiple of the propagation step size " << step << " s";
                throw std::invalid_argument(msg.str());
            }
            double *values = control->as<ompl::control::RealVectorControlSpace::ControlType>()->values;
            for (unsigned int a = 0; a < trajectory.dim(); ++a)
                values[a] = p.input()[a];
            if (yawRate)
                values[trajectory.dim()] = p.yawRate();
            writeFlatState(space, p.end(), state);
            path.append(state, control, p.duration());
        }
        si->freeState(state);
        si->freeControl(control);
        return path;
    }
}  // namespace flatlattice
