/// @file FlatStateSpace.h
/// @brief An OMPL state space of quadrotor flat outputs: position and its first k-1 derivatives.
#pragma once

#include "flatlattice/core/Types.h"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <memory>
#include <vector>

namespace flatlattice
{
    /// @brief Flat-output state space: dimension 2 or 3, control order k in 1..4.
    ///
    /// A state of order k holds position and its first k-1 derivatives, each a `dim`-vector, laid out
    /// as [p, v, a, j] (first k blocks) in a RealVectorStateSpace of dimension dim * k, so OMPL's
    /// ODE, control and serialisation machinery can address every value through
    /// getValueAddressAtIndex. The control (the k-th derivative) is not part of the state: k = 1 is
    /// velocity control on p, k = 3 jerk control on (p, v, a).
    ///
    /// Bounds: position within the position bounds; derivative m within +-limit(m) per axis
    /// (the box of the per-axis limits, which contains the Euclidean ball). The distance is the
    /// Euclidean distance of the stacked vector and interpolation is linear, a geodesic of it, so
    /// every check of StateSpace::sanityChecks() holds. The default projection (registered as
    /// "position" and as the default) maps a state onto its position, so KPIECE and other
    /// projection-based planners work.
    ///
    /// With yaw, one more value follows the derivatives: the yaw (rad), within [-pi, pi] (states
    /// hold it wrapped; FlatState::yaw need not be), an angle to distance(), interpolate() and
    /// enforceBounds(): its difference is the shorter arc, interpolation turns along it and wraps,
    /// and a yaw outside is wrapped rather than clamped, so a path that turns through +-pi stays a
    /// short motion. The yaw rate is then a control, as the k-th derivative is.
    ///
    /// Use setPositionBounds() and setLimits() rather than RealVectorStateSpace::setBounds().
    class FlatStateSpace : public ompl::base::RealVectorStateSpace
    {
    public:
        /// The bound of the yaw value: pi.
        static constexpr double kYawBound = 3.14159265358979323846;

        /// @param yaw  whether the space holds a yaw (dimension dim * order + 1)
        /// @throws std::invalid_argument for dim outside 2..3, order outside 1..4 or limits not > 0
        FlatStateSpace(unsigned int dim, unsigned int order, const FlatLimits &limits = {}, bool yaw = false);

        unsigned int getSpatialDimension() const { return spatialDim_; }
        unsigned int getOrder() const { return order_; }
        /// Whether the states hold a yaw (at index dim * order).
        bool hasYaw() const { return yaw_; }

        /// @throws std::invalid_argument for non-finite bounds or low > high
        void setPositionBounds(const Vec3 &low, const Vec3 &high);
        void setPositionBounds(const ompl::base::RealVectorBounds &bounds);
        /// The position bounds (dimension dim).
        ompl::base::RealVectorBounds getPositionBounds() const;

        /// @throws std::invalid_argument for limits that are not finite and > 0
        void setLimits(const FlatLimits &limits);
        const FlatLimits &getLimits() const { return limits_; }
        /// limit of derivative m (1 velocity, 2 acceleration, 3 jerk)
        double getLimit(unsigned int m) const;

        /// The m-th derivative (m < order) of a state; z is 0 for planar spaces.
        Vec3 getDerivative(const ompl::base::State *state, unsigned int m) const;
        void setDerivative(ompl::base::State *state, unsigned int m, const Vec3 &value) const;
        Vec3 getPosition(const ompl::base::State *state) const { return getDerivative(state, 0); }
        /// All derivatives the state holds, the higher ones zero, and its yaw (0 without yaw).
        FlatState getFlatState(const ompl::base::State *state) const;
        /// Writes the first `order` derivatives of s and, with yaw, wrapAngle(s.yaw).
        void setFlatState(ompl::base::State *state, const FlatState &s) const;

        void registerProjections() override;
        /// The Euclidean distance of the stacked values, the yaw's difference the shorter arc.
        double distance(const ompl::base::State *state1, const ompl::base::State *state2) const override;
        /// Linear in every value, the yaw along the shorter arc (wrapped into [-pi, pi]).
        void interpolate(const ompl::base::State *from, const ompl::base::State *to, double t,
                         ompl::base::State *state) const override;
        /// Clamps the derivatives into their bounds and wraps the yaw into [-pi, pi].
        void enforceBounds(ompl::base::State *state) const override;

        /// One allocation per state, the values right after the state (RealVectorStateSpace makes
        /// two). States of this space must be freed by its freeState() (as OMPL always does).
        ompl::base::State *allocState() const override;
        /// @brief Appends n states made in one allocation to `out`: for the many states of a dense
        /// path (1,476 for the corridor query). Each is freed by freeState() as any other, in any
        /// order and from any thread; the allocation goes with the last.
        /// @throws std::bad_alloc
        void allocStates(std::size_t n, std::vector<ompl::base::State *> &out) const;
        void freeState(ompl::base::State *state) const override;

    private:
        static void validateLimits(const FlatLimits &limits);
        void applyBounds(const Vec3 &low, const Vec3 &high);

        unsigned int spatialDim_;
        unsigned int order_;
        bool yaw_;
        FlatLimits limits_;
    };

    using FlatStateSpacePtr = std::shared_ptr<FlatStateSpace>;

    /// @name Flat states in OMPL states of a FlatStateSpace or of a plain RealVectorStateSpace
    /// (whose leading `dim` values are taken as position; its other values are left alone).
    /// @{
    /// The spatial dimension a space offers for flat outputs: the FlatStateSpace's, or 2 or 3
    /// for a RealVectorStateSpace of that dimension; 0 when the space is not supported.
    unsigned int flatDimensionOf(const ompl::base::StateSpace *space);
    /// Reads the derivatives the space holds (position only for a RealVectorStateSpace).
    /// @throws std::invalid_argument when flatDimensionOf(space) is 0
    FlatState readFlatState(const ompl::base::StateSpace *space, const ompl::base::State *state);
    /// Writes the derivatives the space holds.
    /// @throws std::invalid_argument when flatDimensionOf(space) is 0
    void writeFlatState(const ompl::base::StateSpace *space, const FlatState &s, ompl::base::State *state);
    /// A ProblemDefinition with one start and a GoalState (threshold `tolerance`) from flat states,
    /// for a FlatStateSpace or a 2-D/3-D RealVectorStateSpace.
    /// @throws std::invalid_argument when flatDimensionOf(space) is 0
    ompl::base::ProblemDefinitionPtr makeProblemDefinition(const ompl::base::SpaceInformationPtr &si,
                                                           const FlatState &start, const FlatState &goal,
                                                           double tolerance);
    /// @}

    /// @brief Projection of a flat state (or a plain RealVectorStateSpace state) onto its position.
    class PositionProjection : public ompl::base::ProjectionEvaluator
    {
    public:
        /// @param space  a FlatStateSpace or RealVectorStateSpace; `dim` leading values are projected
        PositionProjection(const ompl::base::StateSpace *space, unsigned int dim,
                           const ompl::base::RealVectorBounds &positionBounds);
        unsigned int getDimension() const override { return dim_; }
        void defaultCellSizes() override;
        void project(const ompl::base::State *state, Eigen::Ref<Eigen::VectorXd> projection) const override;

        /// Cells per axis of the default grid (KPIECE's discretisation).
        static constexpr double kCellsPerAxis = 20.0;

    private:
        unsigned int dim_;
        ompl::base::RealVectorBounds positionBounds_;
    };
}  // namespace flatlattice
