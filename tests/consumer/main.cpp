// Uses the installed package: a state space, a primitive and the heuristic.
#include <flatlattice/FlatStateSpace.h>
#include <flatlattice/Lqmt.h>
#include <flatlattice/Primitive.h>

#include <iostream>

int main()
{
    flatlattice::FlatStateSpace space(3, 3);
    space.setPositionBounds(flatlattice::Vec3(0, 0, 0), flatlattice::Vec3(10, 10, 5));
    space.setup();
    const flatlattice::Primitive p(flatlattice::FlatState{}, flatlattice::Vec3(1, 0, 0), 1.0, 3, 3);
    const flatlattice::Lqmt h(3, 10.0, 2.0);
    const double cost = h.cost(flatlattice::FlatState{}, p.end(), 2);
    std::cout << "consumer: end x " << p.end().p().x() << ", LQMT " << cost << "\n";
    return cost > 0.0 && cost <= p.cost(10.0) ? 0 : 1;
}
