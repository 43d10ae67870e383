/// @file GoalShot.h
/// @brief Analytic expansion: the least-effort piecewise-constant input from a state into the goal
/// (internal header).
#pragma once

#include "flatlattice/core/Types.h"

#include <Eigen/Dense>

#include <array>
#include <limits>
#include <vector>

namespace flatlattice::detail
{
    /// The goal a shot aims at and the inputs it may use.
    struct ShotGoal
    {
        unsigned int order = 1;   ///< control order k in 1..4
        unsigned int dim = 3;     ///< 2 or 3 (z stays where it is in 2-D)
        double tau = 1.0;         ///< each piece's duration (the lattice's), > 0
        double rho = 0.0;         ///< the time weight of the cost
        Vec3 uMax{Vec3::Zero()};  ///< per axis, the largest |input| a piece may hold
        Vec3 position{Vec3::Zero()};
        double radius = 0.0;           ///< the goal's position threshold
        bool perAxis = false;          ///< the threshold per axis (a box), else a ball
        bool fixVelocity = false;      ///< the end velocity equals `velocity` (order >= 2)
        bool fixAcceleration = false;  ///< the end acceleration equals `acceleration` (order >= 3)
        Vec3 velocity{Vec3::Zero()};
        Vec3 acceleration{Vec3::Zero()};
        unsigned int maxPieces = 16;  ///< the longest shot, in pieces of tau
    };

    /// A shot: `inputs.size()` pieces of tau, each holding its input and turning the yaw at
    /// `yawRate`, and its cost sum (|u_i|^2 + w^2 + rho) tau (the lattice's cost).
    struct Shot
    {
        std::vector<Vec3> inputs;
        double yawRate = 0.0;
        double cost = 0.0;
    };

    /// @brief The shots from a state into a goal: for each number of pieces N up to maxPieces the
    /// input of least effort sum |u_i|^2 tau that brings the position, after N tau, to the point of
    /// the goal's ball (or box) nearest the free drift of the state, pulled in by kShotTarget (and
    /// the velocity and acceleration to theirs where fixed).
    ///
    /// Per axis a minimum-norm solution of a linear system whose matrix depends on N alone (built
    /// once here): the discrete-time counterpart of the LQMT polynomial, in pieces the lattice's
    /// Primitive holds exactly. Limits and collisions are the caller's.
    class GoalShots
    {
    public:
        explicit GoalShots(const ShotGoal &goal);
        /// The shots from s, cheapest first, at most `count`; shots whose input exceeds uMax on an
        /// axis, and shots that cost `below` or more, are left out (their inputs never made). With a
        /// `yawTurn` (rad), each shot also turns the yaw by it at the constant rate
        /// yawTurn / (N tau), its effort in the cost, and lengths that would turn faster than
        /// yawRateMax are left out.
        std::vector<Shot> from(const FlatState &s, unsigned int count, double yawTurn = 0.0, double yawRateMax = 0.0,
                               double below = std::numeric_limits<double>::infinity()) const;

    private:
        struct Pieces
        {
            unsigned int n;
            std::vector<std::array<double, 3>> c;  ///< per piece, how its input moves each row's derivative at the end
            Eigen::Matrix3d gramInverse;           ///< of the rows' Gram matrix (top-left rows x rows)
        };
        /// The shot of p.n pieces: its cost, and its inputs when `inputs` is given (false when an
        /// input exceeds uMax).
        bool solve(const FlatState &s, const Pieces &p, double &cost, std::vector<Vec3> *inputs) const;

        ShotGoal goal_;
        unsigned int rows_ = 1;  ///< position, then velocity and acceleration where fixed
        std::array<unsigned int, 3> derivative_{{0, 0, 0}};
        std::vector<Pieces> pieces_;
    };

    /// The shots aim this far into the goal's threshold (a fraction of it), so that their ends
    /// satisfy the goal despite rounding.
    constexpr double kShotTarget = 0.98;
}  // namespace flatlattice::detail
