#include "flatlattice/ompl/FlatStatePropagator.h"

#include "core/Validate.h"
#include "flatlattice/core/Primitive.h"

#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <stdexcept>

namespace flatlattice
{
    namespace oc = ompl::control;

    FlatStatePropagator::FlatStatePropagator(const oc::SpaceInformationPtr &si)
      : oc::StatePropagator(si), space_(dynamic_cast<const FlatStateSpace *>(si->getStateSpace().get()))
    {
        if (space_ == nullptr)
            throw std::invalid_argument("flatlattice: FlatStatePropagator needs a FlatStateSpace, got state space '" +
                                        si->getStateSpace()->getName() + "'");
        const auto *cs = dynamic_cast<const oc::RealVectorControlSpace *>(si->getControlSpace().get());
        if (cs == nullptr || cs->getDimension() != space_->getSpatialDimension())
            throw std::invalid_argument(
                "flatlattice: FlatStatePropagator needs a RealVectorControlSpace of dimension " +
                std::to_string(space_->getSpatialDimension()) + ", got control space '" +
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
        const Primitive primitive(space_->getFlatState(state), input, 1.0, space_->getOrder(), dim);
        FlatState end;
        for (unsigned int m = 0; m < space_->getOrder(); ++m)
            end.d[m] = primitive.derivative(m, duration);
        end.yaw = primitive.yaw(duration);  // held: the controls are the position's input
        space_->setFlatState(result, end);
    }

    oc::SpaceInformationPtr makeFlatControlSpaceInformation(const FlatStateSpacePtr &space, double bound, double boundZ,
                                                            double stepSize, unsigned int minSteps,
                                                            unsigned int maxSteps)
    {
        detail::requirePositive("control bound", bound);
        detail::requirePositive("control bound z", boundZ);
        detail::requirePositive("propagation step size", stepSize);
        if (minSteps == 0 || minSteps > maxSteps)
            throw std::invalid_argument("flatlattice: control durations must be 1 <= minSteps <= maxSteps (got " +
                                        std::to_string(minSteps) + ", " + std::to_string(maxSteps) + ")");
        const unsigned int dim = space->getSpatialDimension();
        auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, dim);
        ompl::base::RealVectorBounds cb(dim);
        for (unsigned int i = 0; i < dim; ++i)
        {
            cb.low[i] = -(i == 2 ? boundZ : bound);
            cb.high[i] = i == 2 ? boundZ : bound;
        }
        cspace->setBounds(cb);
        auto si = std::make_shared<oc::SpaceInformation>(space, cspace);
        si->setStatePropagator(std::make_shared<FlatStatePropagator>(si));
        si->setPropagationStepSize(stepSize);
        si->setMinMaxControlDuration(minSteps, maxSteps);
        return si;
    }
}  // namespace flatlattice
