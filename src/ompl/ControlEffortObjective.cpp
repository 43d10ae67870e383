#include "flatlattice/ompl/ControlEffortObjective.h"

#include "core/Validate.h"
#include "flatlattice/ompl/FlatStatePropagator.h"

#include <ompl/control/SpaceInformation.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace flatlattice
{
    namespace
    {
        const FlatStateSpace *flatSpaceOf(const ob::SpaceInformationPtr &si)
        {
            const auto *space = dynamic_cast<const FlatStateSpace *>(si->getStateSpace().get());
            if (space == nullptr)
                throw std::invalid_argument("flatlattice: ControlEffortObjective needs a FlatStateSpace (got '" +
                                            si->getStateSpace()->getName() + "')");
            return space;
        }

        double checkedRho(double rho)
        {
            if (!std::isfinite(rho) || rho < 0.0)
                throw std::invalid_argument("flatlattice: ControlEffortObjective rho must be finite and >= 0 (got " +
                                            std::to_string(rho) + ")");
            return rho;
        }
    }  // namespace

    ControlEffortObjective::ControlEffortObjective(const ob::SpaceInformationPtr &si, double rho)
      : ob::OptimizationObjective(si)
      , space_(flatSpaceOf(si))
      , rho_(checkedRho(rho))
      , lqmt_(space_->getOrder(), rho_, space_->getLimits().velocity)
    {
        if (const auto *csi = dynamic_cast<const oc::SpaceInformation *>(si.get()))
        {
            const auto *cspace = dynamic_cast<const oc::RealVectorControlSpace *>(csi->getControlSpace().get());
            // (with the yaw rate after the input, its square adds to the effort: Primitive::cost)
            if (cspace == nullptr ||
                (cspace->getDimension() != space_->getSpatialDimension() && !controlsYawRate(*csi)))
                throw std::invalid_argument(
                    "flatlattice: ControlEffortObjective needs a RealVectorControlSpace of "
                    "dimension " +
                    std::to_string(space_->getSpatialDimension()) + " (got '" + csi->getControlSpace()->getName() +
                    "')");
            step_ = csi->getPropagationStepSize();
            controlDim_ = cspace->getDimension();
        }
        description_ = "Control effort + rho duration";
    }

    ob::Cost ControlEffortObjective::controlCostFor(const oc::Control *control, double duration) const
    {
        if (controlDim_ == 0)
            throw std::invalid_argument(
                "flatlattice: ControlEffortObjective: control costs need a control "
                "SpaceInformation");
        if (!(duration >= 0.0))
            throw std::invalid_argument("flatlattice: ControlEffortObjective: duration must be >= 0 (got " +
                                        std::to_string(duration) + ")");
        const double *u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
        double u2 = 0.0;
        for (unsigned int a = 0; a < controlDim_; ++a)
            u2 += u[a] * u[a];
        return ob::Cost((u2 + rho_) * duration);
    }

    ob::Cost ControlEffortObjective::pathCost(const oc::PathControl &path) const
    {
        ob::Cost total = identityCost();
        for (std::size_t i = 0; i < path.getControlCount(); ++i)
            total = combineCosts(total, controlCostFor(path.getControl(i), path.getControlDuration(i)));
        return total;
    }

    ob::Cost ControlEffortObjective::stateCost(const ob::State * /*state*/) const
    {
        return identityCost();
    }

    ob::Cost ControlEffortObjective::motionCost(const ob::State *s1, const ob::State *s2) const
    {
        return ob::Cost(lqmt_.solve(space_->getFlatState(s1), space_->getFlatState(s2), space_->getOrder() - 1).cost);
    }

#if OMPL_VERSION_VALUE >= 2000000
    ob::Cost ControlEffortObjective::controlCost(const oc::Control *control, unsigned int steps) const
    {
        return controlCostFor(control, steps * step_);
    }

    ob::Cost ControlEffortObjective::controlMotionCost(const ob::State * /*s1*/, const oc::Control *control,
                                                       unsigned int steps, const ob::State * /*s2*/) const
    {
        return controlCost(control, steps);
    }
#endif
}  // namespace flatlattice
