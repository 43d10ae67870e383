// The paper's experiments with this implementation (doc/experiments.md, made by scripts/experiments).
//
//   flatlattice-experiments SOURCE_DIR OUT.csv
//
// Each order's input bound: its derivative's limit, capped so one step of tau reaches the limit of
// the derivative below. Runs four experiments on the bundled forest, window and corridor scenes and the skir cloud
// (benchmarks/scenes/skir-jerk-27.yaml, whose cloud is examples/scenes/mpl/skir_cloud.ply) and writes one
// CSV row per planning run: experiment, scene, variant, order, hierarchical, rho, body, width, status, expansions,
// prior_expansions, solve_time_s, effort, duration, cost.
//   1. orders 1-4 on the same scenes;  2. hierarchical vs plain at order 3;
//   3. ellipsoid vs sphere through slots of decreasing width, at acceleration control and at jerk
//      with flight limits (examples/scenes/window-flight.yaml), and through a horizontal slot of
//      decreasing height at jerk with those limits;  4. a sweep of rho.
// Budgets are in expansions (100,000) with a 30 s time limit per run.
#include "ompl/OmplCompat.h"

#include <flatlattice/collision/FclObstacles.h>
#include <flatlattice/io/Scene.h>
#include <flatlattice/planner/LatticePlanner.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace ob = ompl::base;

namespace
{
    constexpr double kTimeLimit = 30.0;
    constexpr const char *kMaxExpansions = "100000";

    struct Run
    {
        std::string experiment, scene, variant;
        double width = 0.0;  // slot width (experiment 3)
    };

    /// Replaces or adds a planner parameter of the scene.
    void setParam(flatlattice::Scene &scene, const std::string &key, const std::string &value)
    {
        for (auto &kv : scene.plannerParams)
            if (kv.first == key)
            {
                kv.second = value;
                return;
            }
        scene.plannerParams.emplace_back(key, value);
    }

    /// The input bound for an order: its derivative's limit, but no more than one step of tau takes
    /// the derivative below to its limit (otherwise every non-zero input breaks a limit at once);
    /// for snap, also no more than a pulse (+u, -u) takes acceleration to its limit.
    std::string inputBound(const flatlattice::Scene &scene, unsigned int order, double tau)
    {
        const double limit[4] = {0.0, scene.limits.velocity, scene.limits.acceleration, scene.limits.jerk};
        double u = order == 1 ? limit[1] : order < 4 ? std::min(limit[order], limit[order - 1] / tau) : 0.0;
        if (order == 4)  // snap: one step to j_max, and a pulse (+u, -u) to a_max
            u = std::min(limit[3] / tau, limit[2] / (tau * tau));
        return std::to_string(u);
    }

    double tauOf(const flatlattice::Scene &scene)
    {
        for (const auto &kv : scene.plannerParams)
            if (kv.first == "tau")
                return std::stod(kv.second);
        return 0.2;
    }

    void plan(std::ofstream &csv, const Run &run, flatlattice::Scene scene)
    {
        setParam(scene, "max_expansions", kMaxExpansions);
        setParam(scene, "order", std::to_string(scene.order));
        const auto planning = flatlattice::makeScenePlanning(scene);
        planning.planner->setup();
        auto &lattice = dynamic_cast<flatlattice::LatticePlanner &>(*planning.planner);
        const auto t0 = std::chrono::steady_clock::now();
        const auto status = planning.planner->solve(ob::timedPlannerTerminationCondition(kTimeLimit));
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const bool exact = status == ob::PlannerStatus::EXACT_SOLUTION;
        const auto &t = lattice.getTrajectory();
        std::ostringstream row;
        row << run.experiment << "," << run.scene << "," << run.variant << "," << scene.order << ","
            << (lattice.isHierarchical() ? 1 : 0) << "," << lattice.getRho() << ","
            << (scene.hasBody ? (scene.sphereBody ? "sphere" : "ellipsoid") : "point") << "," << run.width << ","
            << (exact                                      ? "solved"
                : flatlattice::detail::isExhausted(status) ? "exhausted"
                                                           : "unsolved")
            << "," << lattice.expansions() << "," << lattice.priorExpansions() << "," << seconds << ",";
        if (exact && t)
            row << t->controlEffort() << "," << t->duration() << "," << t->cost(lattice.getRho());
        else
            row << ",,";
        csv << row.str() << "\n" << std::flush;
        std::fprintf(stderr, "%s\n", row.str().c_str());
    }
}  // namespace

int main(int argc, char **argv)
{
    try
    {
        if (argc != 3)
            throw std::invalid_argument("usage: flatlattice-experiments SOURCE_DIR OUT.csv");
        const std::string src = argv[1];
        std::ofstream csv(argv[2]);
        if (!csv)
            throw std::runtime_error(std::string("cannot write ") + argv[2]);
        ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
        csv << "experiment,scene,variant,order,hierarchical,rho,body,width,status,expansions,prior_expansions,"
               "solve_time_s,effort,duration,cost\n";

        const auto forest = flatlattice::Scene::load(src + "/examples/scenes/forest.yaml");
        auto window = flatlattice::Scene::load(src + "/examples/scenes/window.yaml");
        window.limits.jerk = 100.0;  // the scene gives none (default 10: too little to roll in time)
        const auto skir27 = flatlattice::Scene::load(src + "/benchmarks/scenes/skir-jerk-27.yaml");
        auto corridor = flatlattice::Scene::load(src + "/examples/scenes/corridor.yaml");
        corridor.limits.jerk = 1.0;  // as benchmarks/scenes/corridor-jerk.yaml (the scene gives none)
        const std::vector<std::pair<const char *, const flatlattice::Scene *>> scenes{
            {"forest", &forest}, {"window", &window}, {"corridor", &corridor}, {"skir", &skir27}};

        // 1. control order 1..4, each with the default input bound (the limit of the input's
        //    derivative; j_max / tau for snap); skir with its 27-control query's settings otherwise
        //    (u_max_z 10, epsilon 2)
        for (const auto &[name, sc] : scenes)
            for (unsigned int order = 1; order <= 4; ++order)
            {
                flatlattice::Scene s = *sc;
                s.order = order;
                setParam(s, "u_max", inputBound(s, order, tauOf(s)));
                plan(csv, Run{"orders", name, "order " + std::to_string(order)}, s);
            }

        // 2. hierarchical vs plain at order 3
        for (const auto &[name, sc] : scenes)
            for (int h = 0; h < 2; ++h)
            {
                flatlattice::Scene s = *sc;
                if (sc != &skir27)
                {
                    s.order = 3;
                    setParam(s, "u_max", inputBound(s, 3, tauOf(s)));
                    setParam(s, "u_samples", "2");  // 125 controls (25 in 2-D): where the hierarchy matters
                }
                setParam(s, "hierarchical", h ? "1" : "0");
                plan(csv, {"hierarchy", name, h ? "hierarchical" : "plain"}, s);
            }

        // 3. ellipsoid vs sphere through a slot of decreasing width (the window scene's wall), at
        //    acceleration control (window.yaml) and at jerk within a real quadrotor's thrust and tilt
        //    limits (window-flight.yaml)
        const auto windowFlight = flatlattice::Scene::load(src + "/examples/scenes/window-flight.yaml");
        for (const auto &[experiment, base] :
             {std::pair<const char *, const flatlattice::Scene *>{"gaps", &window}, {"gaps-flight", &windowFlight}})
            for (int w = 100; w >= 40; w -= 5)
                for (int sphere = 0; sphere < 2; ++sphere)
                {
                    flatlattice::Scene s = *base;
                    const double width = w / 100.0, half = (6.0 - width) / 4.0;  // wall y in [-3, 3]
                    auto fcl = std::make_shared<flatlattice::FclObstacles>();
                    fcl->addBox(flatlattice::Vec3(2.02, -3.0 + half, 1.5), flatlattice::Vec3(0.04, 2 * half, 4));
                    fcl->addBox(flatlattice::Vec3(2.02, 3.0 - half, 1.5), flatlattice::Vec3(0.04, 2 * half, 4));
                    s.obstacles =
                        std::make_shared<flatlattice::ObstacleGroup>(std::vector<flatlattice::ObstaclesPtr>{fcl});
                    if (sphere)
                    {
                        s.sphereBody = true;
                        s.bodyHalfHeight = s.bodyRadius;
                    }
                    setParam(s, "anytime", "0");  // passable or not: the first plan (window-flight's epsilon 5)
                    Run run{experiment, base == &window ? "window" : "window-flight", sphere ? "sphere" : "ellipsoid",
                            width};
                    plan(csv, run, s);
                }

        // 3c. a horizontal slot (a letterbox) of decreasing height at jerk within the same limits: the
        //     ellipsoid passes level, a sphere of its radius cannot
        for (int h = 100; h >= 20; h -= 5)
            for (int sphere = 0; sphere < 2; ++sphere)
            {
                flatlattice::Scene s = windowFlight;
                const double height = h / 100.0, below = 1.5 - height / 2, above = 1.5 + height / 2;
                auto fcl = std::make_shared<flatlattice::FclObstacles>();
                fcl->addBox(flatlattice::Vec3(2.02, 0, (below - 2.0) / 2), flatlattice::Vec3(0.04, 6, below + 2.0));
                fcl->addBox(flatlattice::Vec3(2.02, 0, (above + 5.0) / 2), flatlattice::Vec3(0.04, 6, 5.0 - above));
                s.obstacles = std::make_shared<flatlattice::ObstacleGroup>(std::vector<flatlattice::ObstaclesPtr>{fcl});
                if (sphere)
                {
                    s.sphereBody = true;
                    s.bodyHalfHeight = s.bodyRadius;
                }
                setParam(s, "anytime", "0");
                plan(csv, Run{"gaps-horizontal", "letterbox-flight", sphere ? "sphere" : "ellipsoid", height}, s);
            }

        // 4. the weight of time, at each scene's own order and inputs (acceleration; skir at jerk)
        for (const auto &[sceneName, sc] : scenes)
        {
            if (sc == &window)
                continue;  // its slot admits few plans: the sweep shows little
            for (double rho : {0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 10000.0})
            {
                flatlattice::Scene s = *sc;
                setParam(s, "rho", std::to_string(rho));
                std::ostringstream name;
                name << "rho " << rho;
                plan(csv, {"rho", sceneName, name.str()}, s);
            }
        }
        return 0;
    }
    catch (const std::exception &e)
    {
        std::cerr << "flatlattice-experiments: " << e.what() << "\n";
        return 2;
    }
}
