// flatlattice-primitives: the first expansion of a lattice search, printed.
//
// From a start state it generates every primitive of a control set, checks the dynamic limits
// exactly, and ranks the successors by f = g + h with the LQMT heuristic to a goal; the core of
// what LatticePlanner does at every expansion. Usage:
//   flatlattice-primitives [order (1..4, default 3)]
#include <flatlattice/core/ControlSet.h>
#include <flatlattice/core/Flatness.h>
#include <flatlattice/core/Lqmt.h>
#include <flatlattice/core/Primitive.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace
{
    struct Successor
    {
        flatlattice::Vec3 u;
        flatlattice::FlatState end;
        double g, h;
        double maxSpeed, maxAcceleration, tiltDeg;
    };
}  // namespace

int main(int argc, char **argv)
{
    try
    {
        if (argc > 2)
            throw std::invalid_argument("usage: flatlattice-primitives [order]");
        const unsigned int order = argc == 2 ? static_cast<unsigned int>(std::stoul(argv[1])) : 3;
        // The sample problem: hover at (0, 0, 1), goal (11, 0, 1) at rest; the window scene's limits.
        const double tau = 0.2, rho = 100.0, vMax = 5.0, aMax = 10.0;
        const double uMax = order == 1 ? vMax : order == 2 ? aMax : 40.0;
        const flatlattice::ControlSet U(3, uMax, 1);
        const flatlattice::Lqmt lqmt(order, rho, vMax);
        flatlattice::FlatState start, goal;
        start.p() = {0.0, 0.0, 1.0};
        goal.p() = {11.0, 0.0, 1.0};

        std::vector<Successor> successors;
        std::size_t rejected = 0;
        for (const auto &u : U.inputs())
        {
            const flatlattice::Primitive p(start, u, tau, order, 3);
            const double speed = order == 1 ? u.cwiseAbs().maxCoeff() : p.maxAbs(1).maxCoeff();
            const double accel = order >= 2 ? p.maxAbs(2).maxCoeff() : 0.0;
            if (speed > vMax || accel > aMax)
            {
                ++rejected;
                continue;
            }
            double tilt = 0.0;
            for (int i = 0; i <= 10; ++i)
                tilt = std::max(tilt, flatlattice::Flatness::tilt(p.derivative(2, tau * i / 10.0)));
            successors.push_back(
                {u, p.end(), p.cost(rho), lqmt.cost(p.end(), goal, order - 1), speed, accel, tilt * 180.0 / M_PI});
        }
        std::sort(successors.begin(), successors.end(),
                  [](const Successor &a, const Successor &b) { return a.g + a.h < b.g + b.h; });

        std::printf("order %u, tau %.2f s, rho %.0f, |U| = %zu, v_max %.1f, a_max %.1f\n", order, tau, rho, U.size(),
                    vMax, aMax);
        std::printf("start (0, 0, 1) at rest; goal (11, 0, 1) at rest; LQMT from start: %.3f\n",
                    lqmt.cost(start, goal, order - 1));
        std::printf("%zu successors within limits, %zu rejected by the exact limit check\n\n", successors.size(),
                    rejected);
        std::printf("%24s %26s %9s %9s %9s %7s %7s %6s\n", "input u", "end position", "g", "h", "f", "|v|max", "|a|max",
                    "tilt");
        for (const auto &s : successors)
            std::printf("(%6.1f, %6.1f, %6.1f)  (%7.4f, %7.4f, %7.4f) %9.3f %9.3f %9.3f %7.3f %7.3f %5.1f\n", s.u.x(),
                        s.u.y(), s.u.z(), s.end.p().x(), s.end.p().y(), s.end.p().z(), s.g, s.h, s.g + s.h, s.maxSpeed,
                        s.maxAcceleration, s.tiltDeg);
        return 0;
    }
    catch (const std::exception &e)
    {
        std::cerr << "flatlattice-primitives: " << e.what() << "\n";
        return 2;
    }
}
