/// @file Trajectory.h
/// @brief A piecewise-polynomial trajectory: a sequence of motion primitives, exact and C^{k-1}.
#pragma once

#include "flatlattice/Primitive.h"

#include <ompl/base/SpaceInformation.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include <iosfwd>
#include <string>
#include <vector>

namespace flatlattice
{
    /// One sample of a trajectory.
    struct TrajectorySample
    {
        double t;
        FlatState state;  ///< position, velocity, acceleration, jerk (the input included, see Primitive::evaluate)
    };

    /// @brief A sequence of primitives of one order and dimension, each starting where the previous
    /// one ends, so position and its first k-1 derivatives are continuous (C^{k-1}).
    ///
    /// Value type; const queries are thread-safe.
    class Trajectory
    {
    public:
        /// Two states count as the same junction when every value agrees to this relative tolerance.
        static constexpr double kContinuityTolerance = 1e-9;

        /// An empty trajectory that starts at `start` (derivatives >= order ignored).
        /// @throws std::invalid_argument for dim outside 2..3, order outside 1..4, non-finite start
        Trajectory(unsigned int dim, unsigned int order, const FlatState &start);

        unsigned int dim() const { return dim_; }
        unsigned int order() const { return order_; }
        const FlatState &start() const { return start_; }
        /// The state after the last primitive (the start when empty), truncated to the order.
        FlatState end() const;
        const std::vector<Primitive> &primitives() const { return primitives_; }
        bool empty() const { return primitives_.empty(); }
        std::size_t size() const { return primitives_.size(); }

        /// Appends input u for tau seconds from end(): continuity by construction.
        void append(const Vec3 &u, double tau);
        /// Appends a primitive of the same order and dimension.
        /// @throws std::invalid_argument if it does not start at end() within kContinuityTolerance
        void append(const Primitive &primitive);

        /// Total duration T.
        double duration() const;
        /// Start time of primitive i.
        double startTime(std::size_t i) const { return startTimes_[i]; }
        /// The state at t, clamped to [0, T]; at a junction the later primitive is used.
        FlatState evaluate(double t) const;

        /// J_m = integral over [0, T] of |d^m p / dt^m|^2, exact, for m in 1..4. For m > order the
        /// integrand vanishes inside every primitive (the impulses at the junctions are not counted).
        double integralSquaredDerivative(unsigned int m) const;
        /// J_order: the integral of |u|^2.
        double controlEffort() const;
        /// sum of (|u|^2 + rho) tau.
        double cost(double rho) const;
        /// The largest magnitude of derivative m (0..4) over the whole trajectory, exact.
        double maxMagnitude(unsigned int m, LimitNorm norm) const;

        /// Samples at t = 0, dt, 2 dt, ... and always at T. @throws std::invalid_argument if dt <= 0
        std::vector<TrajectorySample> sample(double dt) const;

        /// Dense geometric path with a state every dt seconds (and at every junction), in the state
        /// space of si (a FlatStateSpace, or a RealVectorStateSpace for position only).
        ompl::geometric::PathGeometric toPathGeometric(const ompl::base::SpaceInformationPtr &si, double dt) const;
        /// Control path: the states at the junctions, the inputs as RealVectorControlSpace controls,
        /// the durations. @throws std::invalid_argument if a duration is not a whole multiple of the
        /// propagation step size, or the spaces do not fit
        ompl::control::PathControl toPathControl(const ompl::control::SpaceInformationPtr &si) const;

        /// The header of writeCsv.
        static constexpr const char *kCsvHeader =
            "t,px,py,pz,vx,vy,vz,ax,ay,az,jx,jy,jz,roll,pitch,yaw,thrust,wx,wy,wz,tilt_deg";
        /// CSV with header kCsvHeader: a row at the times of sample(dt). Position and derivatives 1..3
        /// (m, s); roll, pitch, yaw (rad, Z-X-Y Euler angles) and thrust (collective, m/s^2) from
        /// Flatness with the yaw fixed at `yaw`; body rates wx, wy, wz (rad/s, body frame, from the
        /// jerk with the yaw rate 0) and the tilt of the thrust from the vertical (degrees).
        /// The rows before T hold evaluate(t) (inside a primitive, its input included); the row at T
        /// holds end(), the state where the input stops, so derivatives of the order and above are
        /// zero there (a trajectory that comes to rest ends with zero body rates). Below jerk control
        /// (order 1 or 2) the jerk is not defined (the input, velocity or acceleration, jumps at the
        /// junctions): the jerk columns are those of evaluate (0) and the body rates are written as 0.
        void writeCsv(std::ostream &out, double dt, double yaw = 0.0) const;
        /// JSON with the exact primitives: {"format": "flatlattice-trajectory", "version": 1, "dim",
        /// "order", "primitives": [{"start": [[p], [v], ...], "input": [u], "duration": tau}, ...]}.
        /// Doubles are written so that they read back bit for bit.
        void writeJson(std::ostream &out) const;
        std::string toJson() const;
        /// Reads writeJson's format. @throws std::runtime_error naming what is wrong (malformed JSON
        /// with its byte offset, a missing or unknown key, a wrong type, a value out of range, a
        /// primitive that does not start where the previous one ended)
        static Trajectory fromJson(const std::string &text);
        static Trajectory readJson(std::istream &in);

    private:
        unsigned int dim_;
        unsigned int order_;
        FlatState start_;
        std::vector<Primitive> primitives_;
        std::vector<double> startTimes_;  ///< size() + 1 entries: start time of each primitive, then T
    };
}  // namespace flatlattice
