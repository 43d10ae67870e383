#include "flatlattice/ompl/FlatStatePropagator.h"

#include "core/Validate.h"
#include "flatlattice/core/Primitive.h"

#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <cmath>
#include <stdexcept>

namespace flatlattice
{
    namespace oc = ompl::control;

    bool controlsYawRate(const oc::SpaceInformation &si)
    {
        const auto *space = dynamic_cast<const FlatStateSpace *>(si.getStateSpace().get());
        const auto *cs = dynamic_cast<const oc::RealVectorControlSpace *>(si.getControlSpace().get());
        return space != nullptr && cs != nullptr && space->hasYaw() &&
               cs->getDimension() == space->getSpatialDimension() + 1;
    }

    FlatStatePropagator::FlatStatePropagator(const oc::SpaceInformationPtr &si)
      : oc::StatePropagator(si)
      , space_(dynamic_cast<const FlatStateSpace *>(si->getStateSpace().get()))
      , yawRate_(controlsYawRate(*si))
    {
        if (space_ == nullptr)
            throw std::invalid_argument("flatlattice: FlatStatePropagator needs a FlatStateSpace, got state space '" +
                                        si->getStateSpace()->getName() + "'");
        const auto *cs = dynamic_cast<const oc::RealVectorControlSpace *>(si->getControlSpace().get());
        if (cs == nullptr || (cs->getDimension() != space_->getSpatialDimension() && !yawRate_))
            throw std::invalid_argument(
                "flatlattice: FlatStatePropagator needs a RealVectorControlSpace of dimension " +
                std::to_string(space_->getSpatialDimension()) +
                (space_->hasYaw() ? " (or one more, the yaw rate)" : "") + ", got control space '" +
                si->getControlSpace()->getName() + "'");
    }

    void FlatStatePropagator::propagate(const ompl::base::State *state, const oc::Control *control, double duration,
                                        ompl::base::State *result) const
    {
        const unsigned int dim = space_->getSpatialDimension();
        const double *u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
        Vec3 input = Vec3::Zero();
        for (unsigned int i = 0; i < dim; ++i)
            input[i] = u[i];
        // Any positive nominal duration: the polynomial is then evaluated at `duration`, whatever its sign.
        const Primitive primitive(space_->getFlatState(state), input, 1.0, space_->getOrder(), dim,
                                  yawRate_ ? u[dim] : 0.0);
        FlatState end;
        for (unsigned int m = 0; m < space_->getOrder(); ++m)
            end.d[m] = primitive.derivative(m, duration);
        end.yaw = primitive.yaw(duration);  // (held when the controls have no yaw rate)
        space_->setFlatState(result, end);
    }

    oc::SpaceInformationPtr makeFlatControlSpaceInformation(const FlatStateSpacePtr &space, double bound, double boundZ,
                                                            double stepSize, unsigned int minSteps,
                                                            unsigned int maxSteps, double yawRateBound)
    {
        detail::requirePositive("control bound", bound);
        detail::requirePositive("control bound z", boundZ);
        detail::requirePositive("propagation step size", stepSize);
        if (minSteps == 0 || minSteps > maxSteps)
            throw std::invalid_argument("flatlattice: control durations must be 1 <= minSteps <= maxSteps (got " +
                                        std::to_string(minSteps) + ", " + std::to_string(maxSteps) + ")");
        if (!(yawRateBound >= 0.0) || !std::isfinite(yawRateBound))
            throw std::invalid_argument("flatlattice: the yaw-rate bound must be finite and >= 0 (0: the yaw held)");
        if (yawRateBound > 0.0 && !space->hasYaw())
            throw std::invalid_argument("flatlattice: a yaw-rate bound needs a FlatStateSpace with yaw");
        const unsigned int dim = space->getSpatialDimension();
        const unsigned int controls = dim + (yawRateBound > 0.0 ? 1 : 0);
        auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, controls);
        ompl::base::RealVectorBounds cb(controls);
        for (unsigned int i = 0; i < controls; ++i)
        {
            const double b = i == dim ? yawRateBound : i == 2 ? boundZ : bound;
            cb.low[i] = -b;
            cb.high[i] = b;
        }
        cspace->setBounds(cb);
        auto si = std::make_shared<oc::SpaceInformation>(space, cspace);
        si->setStatePropagator(std::make_shared<FlatStatePropagator>(si));
        si->setPropagationStepSize(stepSize);
        si->setMinMaxControlDuration(minSteps, maxSteps);
        return si;
    }
}  // namespace flatlattice
