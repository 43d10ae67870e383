#include "planner/GoalShot.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace flatlattice::detail
{
    namespace
    {
        constexpr double kFactorial[] = {1.0, 1.0, 2.0, 6.0, 24.0};
    }  // namespace

    GoalShots::GoalShots(const ShotGoal &goal) : goal_(goal)
    {
        const unsigned int k = goal_.order;
        if (goal_.fixVelocity && k >= 2)
            derivative_[rows_++] = 1;
        if (goal_.fixAcceleration && k >= 3)
            derivative_[rows_++] = 2;
        for (unsigned int n = rows_; n <= goal_.maxPieces; ++n)
        {
            Pieces p{n, std::vector<std::array<double, 3>>(n), Eigen::Matrix3d::Identity()};
            // piece i holds its input for the last n - i pieces' worth of the polynomial: its share of
            // derivative m at the end is tau^e ((n - i)^e - (n - i - 1)^e) / e!, e = k - m
            for (unsigned int i = 0; i < n; ++i)
                for (unsigned int r = 0; r < rows_; ++r)
                {
                    const unsigned int e = k - derivative_[r];
                    const double left = static_cast<double>(n - i);
                    p.c[i][r] = std::pow(goal_.tau, e) * (std::pow(left, e) - std::pow(left - 1.0, e)) / kFactorial[e];
                }
            Eigen::Matrix3d gram = Eigen::Matrix3d::Identity();
            gram.topLeftCorner(rows_, rows_).setZero();
            for (unsigned int i = 0; i < n; ++i)
                for (unsigned int r = 0; r < rows_; ++r)
                    for (unsigned int q = 0; q < rows_; ++q)
                        gram(r, q) += p.c[i][r] * p.c[i][q];
            const Eigen::LDLT<Eigen::Matrix3d> ldlt(gram);
            if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0))
                continue;
            p.gramInverse = ldlt.solve(Eigen::Matrix3d::Identity());
            pieces_.push_back(std::move(p));
        }
    }

    bool GoalShots::solve(const FlatState &s, const Pieces &p, double &cost, std::vector<Vec3> *inputs) const
    {
        const unsigned int k = goal_.order;
        const double T = static_cast<double>(p.n) * goal_.tau;
        // the free drift of s over T, per row's derivative
        std::array<Vec3, 3> drift;
        for (unsigned int r = 0; r < rows_; ++r)
        {
            drift[r].setZero();
            double power = 1.0;
            for (unsigned int j = derivative_[r]; j < k; ++j)
            {
                drift[r] += s.d[j] * (power / kFactorial[j - derivative_[r]]);
                power *= T;
            }
        }
        // where the position aims: the goal's point nearest the drift, pulled in by kShotTarget
        Vec3 target = drift[0];
        const double reach = kShotTarget * goal_.radius;
        if (goal_.perAxis)
        {
            for (unsigned int a = 0; a < goal_.dim; ++a)
                target[a] = std::clamp(drift[0][a], goal_.position[a] - reach, goal_.position[a] + reach);
        }
        else
        {
            Vec3 off = drift[0] - goal_.position;
            if (goal_.dim == 2)
                off.z() = 0.0;
            const double d = off.norm();
            if (d > reach)
                for (unsigned int a = 0; a < goal_.dim; ++a)
                    target[a] = goal_.position[a] + off[a] * (reach / d);
        }
        // per axis the minimum-norm input c^T G^-1 b, of effort tau b^T G^-1 b
        std::array<Eigen::Vector3d, 3> lambda;
        double effort = 0.0;
        for (unsigned int a = 0; a < goal_.dim; ++a)
        {
            Eigen::Vector3d b = Eigen::Vector3d::Zero();
            b[0] = target[a] - drift[0][a];
            for (unsigned int r = 1; r < rows_; ++r)
                b[r] = (derivative_[r] == 1 ? goal_.velocity[a] : goal_.acceleration[a]) - drift[r][a];
            lambda[a] = p.gramInverse * b;
            effort += goal_.tau * b.dot(lambda[a]);
        }
        cost = effort + goal_.rho * T;
        if (inputs == nullptr)
            return true;
        inputs->assign(p.n, Vec3::Zero());
        for (unsigned int i = 0; i < p.n; ++i)
        {
            Vec3 &u = (*inputs)[i];
            for (unsigned int a = 0; a < goal_.dim; ++a)
            {
                for (unsigned int r = 0; r < rows_; ++r)
                    u[a] += p.c[i][r] * lambda[a][r];
                if (!(std::abs(u[a]) <= goal_.uMax[a]))
                    return false;
            }
        }
        return true;
    }

    std::vector<Shot> GoalShots::from(const FlatState &s, unsigned int count, double yawTurn, double yawRateMax,
                                      double below) const
    {
        std::vector<std::pair<double, std::size_t>> costs;
        costs.reserve(pieces_.size());
        for (std::size_t i = 0; i < pieces_.size(); ++i)
        {
            const double T = static_cast<double>(pieces_[i].n) * goal_.tau;
            if (yawTurn != 0.0 && !(std::abs(yawTurn) / T <= yawRateMax))
                continue;
            double cost = 0.0;
            solve(s, pieces_[i], cost, nullptr);
            cost += yawTurn * yawTurn / T;  // (the yaw rate's effort w^2 T)
            if (cost < below)
                costs.emplace_back(cost, i);
        }
        std::sort(costs.begin(), costs.end());
        std::vector<Shot> shots;
        for (const auto &[cost, i] : costs)
        {
            if (shots.size() >= count)
                break;
            Shot shot;
            double translation = 0.0;  // (the cost above without the yaw's part)
            if (solve(s, pieces_[i], translation, &shot.inputs))
            {
                shot.yawRate = yawTurn / (static_cast<double>(pieces_[i].n) * goal_.tau);
                shot.cost = cost;
                shots.push_back(std::move(shot));
            }
        }
        return shots;
    }
}  // namespace flatlattice::detail
