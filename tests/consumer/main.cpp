// Uses the installed package: a state space, a primitive and the heuristic. Prints the OMPL it was
// compiled against (ompl/config.h) and the libompl it runs with (from /proc/self/maps); run.cmake
// checks both against the OMPL flatlattice was configured with.
#include <flatlattice/FlatStateSpace.h>
#include <flatlattice/Lqmt.h>
#include <flatlattice/Primitive.h>
#include <ompl/config.h>

#include <fstream>
#include <iostream>
#include <string>

int main()
{
    flatlattice::FlatStateSpace space(3, 3);
    space.setPositionBounds(flatlattice::Vec3(0, 0, 0), flatlattice::Vec3(10, 10, 5));
    space.setup();
    const flatlattice::Primitive p(flatlattice::FlatState{}, flatlattice::Vec3(1, 0, 0), 1.0, 3, 3);
    const flatlattice::Lqmt h(3, 10.0, 2.0);
    const double cost = h.cost(flatlattice::FlatState{}, p.end(), 2);
    std::cout << "consumer: end x " << p.end().p().x() << ", LQMT " << cost << "\n";
    // (Debian's 1.5.2 defines OMPL_VERSION as "": the numeric macros say it)
    std::cout << "consumer: compiled against OMPL " << OMPL_MAJOR_VERSION << "." << OMPL_MINOR_VERSION << "."
              << OMPL_PATCH_VERSION << "\n";
    std::ifstream maps("/proc/self/maps");
    std::string line, loaded;
    while (std::getline(maps, line))
    {
        const auto slash = line.find('/');
        if (slash != std::string::npos && line.find("/libompl.so", slash) != std::string::npos)
        {
            loaded = line.substr(slash);
            break;
        }
    }
    std::cout << "consumer: running with " << (loaded.empty() ? "no libompl" : loaded) << "\n";
    return cost > 0.0 && cost <= p.cost(10.0) && !loaded.empty() ? 0 : 1;
}
