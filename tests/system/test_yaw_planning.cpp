// Yaw planned as a flat output: a gap passable only at a yaw, flown turned and checked again by the
// benchmarks' dense oracle (every part at its pose, the yaw included); the same gap with the yaw held
// has no way through; random compound-body primitives that turn are never certified where the
// oracle finds contact.
#include "MotionMetrics.h"
#include "flatlattice/collision/EllipsoidValidityChecker.h"
#include "flatlattice/collision/FclObstacles.h"
#include "flatlattice/core/FlightLimits.h"
#include "flatlattice/io/Scene.h"
#include "flatlattice/ompl/FlatGoal.h"
#include "flatlattice/ompl/FlatStatePropagator.h"
#include "flatlattice/ompl/OmplPaths.h"
#include "flatlattice/planner/LatticePlanner.h"

#include "TestUtil.h"

#include <gtest/gtest.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob = ompl::base;
using flatlattice::DenseMotionOracle;
using flatlattice::FlatState;
using flatlattice::LatticePlanner;
using flatlattice::Scene;
using flatlattice::Trajectory;
using flatlattice::Vec3;

namespace
{
    const std::string kSlot = std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/slot-yaw.yaml";
    constexpr double kHalfTurn = 3.14159265358979323846;
    constexpr double kInf = std::numeric_limits<double>::infinity();

    /// Plans the scene to its own expansion budget; the planner's status and plan.
    std::pair<ob::PlannerStatus, std::optional<Trajectory>> plan(const Scene &scene)
    {
        const auto planning = flatlattice::makeScenePlanning(scene);
        planning.planner->setup();
        const ob::PlannerStatus status = planning.planner->solve(ob::plannerNonTerminatingCondition());
        return {status, dynamic_cast<LatticePlanner &>(*planning.planner).getTrajectory()};
    }

    /// A goal of its own: the position within the GoalState's ball, the yaw within 0.3 rad of 1 rad.
    struct YawGoal : ob::GoalState
    {
        using ob::GoalState::GoalState;
        bool isSatisfied(const ob::State *st) const override { return isSatisfied(st, nullptr); }
        bool isSatisfied(const ob::State *st, double *distance) const override
        {
            const auto *space = si_->getStateSpace()->as<flatlattice::FlatStateSpace>();
            const FlatState s = space->getFlatState(st);
            const double far = (s.p() - space->getFlatState(getState()).p()).norm();
            const double gap = std::abs(flatlattice::wrapAngle(s.yaw - 1.0));
            if (distance != nullptr)
                *distance = far + gap;
            return far <= getThreshold() && gap <= 0.3;
        }
    };

    /// The trajectory with every yaw rate 0 and the start's yaw 0: the same path, the yaw held.
    Trajectory heldYaw(const Trajectory &t)
    {
        FlatState start = t.start();
        start.yaw = 0.0;
        Trajectory out(t.dim(), t.order(), start);
        for (const flatlattice::Primitive &p : t.primitives())
            out.append(p.input(), p.duration());
        return out;
    }
}  // namespace

TEST(YawPlanning, AGapPassableOnlyAtAYawIsFlownTurned)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const Scene scene = Scene::load(kSlot);
    ASSERT_TRUE(scene.planYaw);
    const auto [status, trajectory] = plan(scene);
    ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_TRUE(trajectory);
    const Trajectory &t = *trajectory;
    EXPECT_LE((t.end().p() - scene.goal).norm(), scene.goalTolerance);
    EXPECT_LE(std::abs(flatlattice::wrapAngle(t.end().yaw - scene.goalState.yaw)), scene.goalYawTolerance + 1e-12);
    EXPECT_LE(t.maxYawRate(), scene.yawRateMax);
    const flatlattice::FlightExtrema flight = flatlattice::flightExtrema(t);
    EXPECT_GE(flight.minThrust, scene.thrustMin);
    EXPECT_LE(flight.maxThrust, scene.thrustMax);
    EXPECT_LE(flight.maxTilt * 180.0 / 3.14159265358979323846, scene.tiltMax);
    // crossing the wall the frame lies along the slot: its y axis, 0.8 m across, turned by about a
    // quarter turn (|cos yaw| is the share of its length across the slot)
    int crossing = 0;
    for (const auto &sample : t.sample(1e-3))
        if (std::abs(sample.state.p().x() - 2.02) < 0.12)
        {
            EXPECT_LT(std::abs(std::cos(sample.state.yaw)), 0.35) << "t " << sample.t;
            ++crossing;
        }
    EXPECT_GT(crossing, 50);
    // the dense oracle, every millisecond and every part at its pose: no contact; the same path with
    // the yaw held touches the wall (the yaw is what makes it pass)
    const DenseMotionOracle oracle(scene.compoundBody(), scene.obstacles, nullptr, 1e-3);
    EXPECT_TRUE(oracle.collisionFree(t));
    EXPECT_GE(oracle.firstContact(heldYaw(t)), 0.0);

    // without the yaw planned (the scene without yaw_rate_max and the goal's yaw) no plan passes
    Scene held = scene;
    held.planYaw = false;
    held.yawRateMax = std::numeric_limits<double>::infinity();
    held.goalYawTolerance = std::numeric_limits<double>::infinity();
    held.goalState.yaw = 0.0;
    EXPECT_NE(plan(held).first, ob::PlannerStatus::EXACT_SOLUTION);
}

TEST(YawPlanning, TurningCompoundBodiesAreNeverCertifiedIntoContact)
{
    // Random primitives of a long frame turning at random yaw rates past random boxes: the
    // certified check never passes one that the dense oracle (every 0.1 ms) finds touching, and
    // it passes most of the free ones (it is not a check that refuses everything).
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    flatlattice::test::Random rng(2207);
    const Scene scene = Scene::load(kSlot);
    const flatlattice::CompoundBody body = scene.compoundBody();
    auto space = std::make_shared<flatlattice::FlatStateSpace>(3, 3, flatlattice::FlatLimits{10, 20, 100}, true);
    space->setPositionBounds(Vec3(-5, -5, -5), Vec3(10, 10, 10));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    int touching = 0, free = 0, certified = 0;
    for (int i = 0; i < 3000; ++i)
    {
        auto boxes = std::make_shared<flatlattice::FclObstacles>();
        for (int k = 0; k < 4; ++k)
            boxes->addBox(Vec3(rng.uniform(0.5, 3.5), rng.uniform(0.5, 3.5), rng.uniform(0.5, 3.5)),
                          Vec3(rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.6)));
        const flatlattice::EllipsoidValidityChecker checker(si, body, boxes);
        const flatlattice::Primitive q = flatlattice::test::randomPrimitive(rng, 3);
        FlatState start = q.start();
        start.yaw = rng.uniform(-3.2, 3.2);
        const flatlattice::Primitive p(start, q.input(), q.duration(), 3, 3, rng.uniform(-3.0, 3.0));
        Trajectory t(3, 3, p.start());
        t.append(p);
        const bool contact = DenseMotionOracle(body, boxes, nullptr, 1e-4).firstContact(t) >= 0.0;
        const bool valid = checker.isPrimitiveValid(p);
        if (contact)
        {
            ++touching;
            EXPECT_FALSE(valid) << "primitive " << i << " certified through a contact";
        }
        else
        {
            ++free;
            certified += valid ? 1 : 0;
        }
    }
    std::printf("%d touching, %d free of which %d certified\n", touching, free, certified);
    EXPECT_GT(touching, 150);
    EXPECT_GT(free, 300);
    EXPECT_GT(certified, free / 2);
}

TEST(YawPlanning, AFrameSpinningInPlaceIsCheckedBetweenItsInstants)
{
    // A hovering frame that only turns its yaw sweeps its side rotors along an arc: a post on the
    // arc, clear of the first and last poses, is touched only in between. The certified check
    // must refuse every such spin (its instants follow the rotors' speed, yaw rate x offset), and
    // pass the same spins with the post moved off the arc.
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    flatlattice::test::Random rng(2208);
    const flatlattice::CompoundBody body = Scene::load(kSlot).compoundBody();  // rotors 0.3 m out on body y
    auto space = std::make_shared<flatlattice::FlatStateSpace>(3, 3, flatlattice::FlatLimits{10, 20, 100}, true);
    space->setPositionBounds(Vec3(-5, -5, -5), Vec3(5, 5, 5));
    auto si = std::make_shared<ob::SpaceInformation>(space);
    ob::ScopedState<flatlattice::FlatStateSpace> state(space);
    int refused = 0, passed = 0;
    for (int i = 0; i < 60; ++i)
    {
        FlatState start;
        start.p() = Vec3(0, 0, 1);
        start.yaw = rng.uniform(-3.0, 3.0);
        const double rate = (i % 2 == 0 ? 1.0 : -1.0) * rng.uniform(2.4, 3.0);  // a half turn of 0.6 rad or more: the
        const double tau = 0.5;                                                 // ends clear the post
        const flatlattice::Primitive spin(start, Vec3::Zero(), tau, 3, 3, rate);
        // the +y rotor's angle about z is yaw + pi/2; the post halfway along its arc, or off it
        const double mid = start.yaw + 0.5 * kHalfTurn + 0.5 * rate * tau;
        for (const double radius : {0.3, 0.75})
        {
            auto post = std::make_shared<flatlattice::FclObstacles>();
            post->addBox(Vec3(radius * std::cos(mid), radius * std::sin(mid), 1.0), Vec3(0.04, 0.04, 0.5));
            const flatlattice::EllipsoidValidityChecker checker(si, body, post);
            Trajectory t(3, 3, spin.start());
            t.append(spin);
            const bool contact = DenseMotionOracle(body, post, nullptr, 1e-4).firstContact(t) >= 0.0;
            ASSERT_EQ(contact, radius < 0.5) << i;
            if (radius < 0.5)
            {
                // clear of the first and last poses: only the instants between can see it
                for (const FlatState &end : {spin.start(), spin.end()})
                {
                    space->setFlatState(state.get(), end);
                    ASSERT_TRUE(checker.isValid(state.get())) << i;
                }
                EXPECT_FALSE(checker.isPrimitiveValid(spin)) << i;
                refused += checker.isPrimitiveValid(spin) ? 0 : 1;
            }
            else
                passed += checker.isPrimitiveValid(spin) ? 1 : 0;
        }
    }
    EXPECT_EQ(refused, 60);
    EXPECT_EQ(passed, 60);
}

TEST(YawPlanning, AYawNoOneNeedsIsHeld)
{
    // One ellipsoid does not change with the yaw (dependsOnYaw false): with the yaw planned and
    // free at the goal, the search and the plan are those without yaw. A goal that tests the yaw
    // itself (a GoalState subclass) gets it planned.
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const Scene window = Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/window.yaml");
    Scene turning = window;
    turning.planYaw = true;
    turning.yawRateMax = 1.5;
    unsigned long long expansions[2];
    double costs[2];
    for (int k = 0; k < 2; ++k)
    {
        const auto planning = flatlattice::makeScenePlanning(k == 0 ? window : turning, "", {{"anytime", "0"}});
        EXPECT_EQ(planning.space->hasYaw(), k == 1);
        const auto *checker =
            dynamic_cast<const flatlattice::EllipsoidValidityChecker *>(planning.si->getStateValidityChecker().get());
        ASSERT_NE(checker, nullptr);
        EXPECT_FALSE(checker->dependsOnYaw());
        planning.planner->setup();
        ASSERT_EQ(planning.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
        auto &lattice = dynamic_cast<LatticePlanner &>(*planning.planner);
        expansions[k] = lattice.expansions();
        costs[k] = lattice.getTrajectory()->cost(lattice.getRho());
        EXPECT_EQ(lattice.getTrajectory()->maxYawRate(), 0.0);
    }
    EXPECT_EQ(expansions[1], expansions[0]);
    EXPECT_EQ(costs[1], costs[0]);
    // off-axis parts turn with the yaw; parts on the body z axis do not
    const auto frame = flatlattice::makeScenePlanning(Scene::load(kSlot));
    EXPECT_TRUE(dynamic_cast<const flatlattice::EllipsoidValidityChecker &>(*frame.si->getStateValidityChecker())
                    .dependsOnYaw());
    const flatlattice::CompoundBody stack(
        {{flatlattice::SphereBody(0.1), Vec3::Zero()}, {flatlattice::EllipsoidBody(0.2, 0.05), Vec3(0, 0, 0.1)}});
    EXPECT_FALSE(flatlattice::EllipsoidValidityChecker(frame.si, stack, window.obstacles).dependsOnYaw());

    // a goal of its own that asks for a yaw near 1 rad: the yaw is planned for it
    const auto planning = flatlattice::makeScenePlanning(turning, "", {{"anytime", "0"}});
    auto goal = std::make_shared<YawGoal>(planning.si);
    ob::ScopedState<flatlattice::FlatStateSpace> g(planning.space);
    planning.space->setFlatState(g.get(), turning.goalState);
    goal->setState(g);
    goal->setThreshold(turning.goalTolerance);
    planning.pdef->setGoal(goal);
    planning.planner->setup();
    ASSERT_EQ(planning.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    const Trajectory &t = *dynamic_cast<LatticePlanner &>(*planning.planner).getTrajectory();
    EXPECT_LE(std::abs(flatlattice::wrapAngle(t.end().yaw - 1.0)), 0.3);
}

TEST(YawPlanning, TheHeadingFollowsTheVelocityWhereTheFieldOfViewAsks)
{
    // The forest, the start facing away from the goal (yaw 2.5): with fov_half_angle 30 degrees
    // above 0.5 m/s the plan turns the heading along its horizontal velocity before it speeds up,
    // and keeps it there (every millisecond, the oracle); without the constraint the yaw is held
    // facing away.
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    Scene scene = Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/forest.yaml");
    scene.planYaw = true;
    scene.yawRateMax = 1.5;
    scene.start.yaw = 2.5;
    auto worstAngle = [](const Trajectory &t, double minSpeed)
    { return flatlattice::sampleFlight(t, 1e-3, minSpeed).maxHeadingErrorDeg; };
    const auto [freeStatus, free] = plan(scene);
    ASSERT_EQ(freeStatus, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_GT(worstAngle(*free, 0.5), 90.0);
    scene.fovHalfAngle = 30.0;
    scene.fovMinSpeed = 0.5;
    const auto [status, t] = plan(scene);
    ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LE(worstAngle(*t, 0.5), 30.0 + 1e-9);
    EXPECT_GT(t->maxYawRate(), 0.0);
    EXPECT_LE(t->maxYawRate(), 1.5);
    EXPECT_TRUE(DenseMotionOracle(scene.compoundBody(), scene.obstacles, nullptr, 1e-3).collisionFree(*t));
    // the corridor's grid checker answers through shape tokens: the heading is checked before them
    Scene corridor = Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/corridor.yaml");
    corridor.planYaw = true;
    corridor.yawRateMax = 1.5;
    corridor.fovHalfAngle = 10.0;
    corridor.fovMinSpeed = 0.3;
    const auto [corridorStatus, corridorPlan] = plan(corridor);
    ASSERT_EQ(corridorStatus, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LE(worstAngle(*corridorPlan, 0.3), 10.0 + 1e-9);
    // the planner's checker leaves the heading to the primitives: a goal moving sideways with its
    // yaw free (a placeholder 0) is a valid goal; the benchmark's checker, which holds OMPL's
    // planners to the heading at their states, refuses it
    Scene sideways = scene;
    sideways.goalState.v() = Vec3(0.0, 2.0, 0.0);
    sideways.goalVelocityTolerance = 0.5;
    const auto planning = flatlattice::makeScenePlanning(sideways, "", {{"anytime", "0"}});
    ob::ScopedState<flatlattice::FlatStateSpace> goal(planning.space);
    planning.space->setFlatState(goal.get(), sideways.goalState);
    EXPECT_TRUE(planning.si->isValid(goal.get()));
    EXPECT_FALSE(flatlattice::makeSceneValidityChecker(sideways, planning.si, true)->isValid(goal.get()));
    // the constraint needs the yaw planned
    Scene held = scene;
    held.planYaw = false;
    held.yawRateMax = std::numeric_limits<double>::infinity();
    EXPECT_THROW(plan(held), ompl::Exception);
}

namespace
{
    /// OMPL's messages while it lives.
    class CapturedLog : public ompl::msg::OutputHandler
    {
    public:
        CapturedLog() { ompl::msg::useOutputHandler(this); }
        ~CapturedLog() override { ompl::msg::restorePreviousOutputHandler(); }
        CapturedLog(const CapturedLog &) = delete;
        CapturedLog &operator=(const CapturedLog &) = delete;
        void log(const std::string &text, ompl::msg::LogLevel, const char *, int) override { all += text + "\n"; }
        std::string all;
    };
}  // namespace

TEST(YawPlanning, TheHierarchicalPriorStartsAtTheStartsYaw)
{
    // The slot scene with the frame already turned along the slot (start yaw pi/2): the order-2
    // prior plans from that yaw and passes the slot (a prior held at yaw 0 lies across it and
    // finds no way through), and the guided search reaches the goal.
    Scene scene = Scene::load(kSlot);
    scene.start.yaw = 0.5 * kHalfTurn;
    scene.goalYawTolerance = std::numeric_limits<double>::infinity();
    ompl::msg::setLogLevel(ompl::msg::LOG_INFO);
    CapturedLog captured;
    const auto planning = flatlattice::makeScenePlanning(scene, "", {{"hierarchical", "1"}, {"anytime", "0"}});
    planning.planner->setup();
    ASSERT_EQ(planning.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    EXPECT_NE(captured.all.find("order-2 prior: duration"), std::string::npos) << captured.all;
    EXPECT_EQ(captured.all.find("prior found no solution"), std::string::npos) << captured.all;
    EXPECT_GT(dynamic_cast<LatticePlanner &>(*planning.planner).priorExpansions(), 0u);
}

TEST(YawPlanning, AReusedSolutionIsFoundAcrossTheHalfTurn)
{
    // slot-yaw.yaml from yaw 3 to the goal's yaw -3 (0.28 rad on through +-pi): the solution's
    // yaw passes pi, while an OMPL state holds it wrapped into [-pi, pi]. A new start at a node
    // beyond pi is still a state of the last solution, whose rest is reused.
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    Scene scene = Scene::load(kSlot);
    scene.start.yaw = 3.0;
    scene.goalState.yaw = -3.0;
    const auto planning = flatlattice::makeScenePlanning(scene, "", {{"anytime", "0"}});
    auto &lattice = dynamic_cast<LatticePlanner &>(*planning.planner);
    lattice.setReuseSolution(true);
    lattice.setup();
    ASSERT_EQ(lattice.solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    const Trajectory first = *lattice.getTrajectory();
    std::size_t k = 1;
    while (k < first.size() && std::abs(first.primitives()[k].start().yaw) <= kHalfTurn)
        ++k;
    ASSERT_LT(k, first.size()) << "the plan does not turn through pi";
    ob::ScopedState<flatlattice::FlatStateSpace> start(planning.space);
    planning.space->setFlatState(start.get(), first.primitives()[k].start());
    EXPECT_LE(std::abs(planning.space->getFlatState(start.get()).yaw), kHalfTurn);
    planning.pdef->clearStartStates();
    planning.pdef->addStartState(start);
    ASSERT_EQ(lattice.solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(lattice.lastSolutionReused());
    EXPECT_EQ(lattice.getTrajectory()->size(), first.size() - k);
}

TEST(YawPlanning, OnControlsThatHoldTheYawRateThePlanTurnsThroughThem)
{
    // slot-yaw.yaml on a control::SpaceInformation whose controls hold the yaw rate (as the
    // benchmark sets OMPL's control planners up): the lattice's PathControl carries each
    // primitive's yaw rate, PathControl::check() propagates it through the slot, and the control
    // path gives the plan back
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const Scene scene = Scene::load(kSlot);
    auto space = std::make_shared<flatlattice::FlatStateSpace>(3, scene.order, scene.limits, true);
    space->setPositionBounds(scene.boundsLow, scene.boundsHigh);
    auto csi = flatlattice::makeFlatControlSpaceInformation(space, 20.0, 20.0, 0.05, 1, 8, scene.yawRateMax);
    csi->setStateValidityChecker(flatlattice::makeSceneValidityChecker(scene, csi));
    csi->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(csi);
    ob::ScopedState<flatlattice::FlatStateSpace> start(space);
    space->setFlatState(start.get(), scene.start);
    pdef->addStartState(start);
    pdef->setGoal(std::make_shared<flatlattice::FlatGoalRegion>(csi, scene.goalState, scene.goalTolerance, kInf, kInf,
                                                                scene.goalYawTolerance));
    LatticePlanner planner(csi);
    flatlattice::configureLatticePlanner(scene, planner, {{"anytime", "0"}});
    planner.setProblemDefinition(pdef);
    planner.setup();
    ASSERT_EQ(planner.solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    const Trajectory &t = *planner.getTrajectory();
    EXPECT_GT(t.maxYawRate(), 1.0);
    auto *path = pdef->getSolutionPath()->as<ompl::control::PathControl>();
    EXPECT_TRUE(path->check());
    const Trajectory back = flatlattice::trajectoryOfControlPath(*path);
    ASSERT_EQ(back.size(), t.size());
    for (std::size_t i = 0; i < t.size(); ++i)
        EXPECT_EQ(back.primitives()[i].yawRate(), t.primitives()[i].yawRate()) << i;
    EXPECT_TRUE(DenseMotionOracle(scene.compoundBody(), scene.obstacles, nullptr, 1e-3).collisionFree(back));

    // with a plain state checker (no whole-primitive checks) each primitive is checked by the
    // control SpaceInformation's own propagation, yaw rate included: check() tests exactly the
    // states the search tested
    const auto whole = csi->getStateValidityChecker();
    csi->setStateValidityChecker([whole](const ob::State *st) { return whole->isValid(st); });
    csi->setup();
    auto plain = std::make_shared<ob::ProblemDefinition>(csi);
    plain->addStartState(start);
    plain->setGoal(pdef->getGoal());
    LatticePlanner statewise(csi);
    flatlattice::configureLatticePlanner(scene, statewise, {{"anytime", "0"}});
    statewise.setProblemDefinition(plain);
    statewise.setup();
    ASSERT_EQ(statewise.solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_GT(statewise.getTrajectory()->maxYawRate(), 1.0);
    auto *controls = plain->getSolutionPath()->as<ompl::control::PathControl>();
    EXPECT_TRUE(controls->check());
    for (std::size_t i = 0; i < controls->getControlCount(); ++i)
        EXPECT_EQ(controls->getControl(i)->as<ompl::control::RealVectorControlSpace::ControlType>()->values[3],
                  statewise.getTrajectory()->primitives()[i].yawRate())
            << i;
}

namespace
{
    /// The bundled quadrotor frame's window with the yaw planned (free at the goal): the frame can
    /// fly it with the yaw held.
    Scene frameWithYaw()
    {
        Scene scene = Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/window-quadrotor.yaml");
        scene.planYaw = true;
        scene.yawRateMax = 1.5;
        return scene;
    }
}  // namespace

TEST(YawPlanning, AFrameTheHeldYawCanFlyIsAnsweredByTheHeldSearch)
{
    // held_yaw: the held search (the query without yaw) takes turns with the yaw search; its plan
    // is within epsilon of the start's bound and answers, after at most twice the held search's
    // expansions in all. Without the yaw, the same plan.
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    Scene noYaw = Scene::load(std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/window-quadrotor.yaml");
    const auto plain = flatlattice::makeScenePlanning(noYaw, "", {{"anytime", "0"}});
    plain.planner->setup();
    ASSERT_EQ(plain.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    const auto &without = dynamic_cast<LatticePlanner &>(*plain.planner);
    const Scene scene = frameWithYaw();
    const auto planning = flatlattice::makeScenePlanning(scene, "", {{"anytime", "0"}});
    planning.planner->setup();
    ASSERT_EQ(planning.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    auto &lattice = dynamic_cast<LatticePlanner &>(*planning.planner);
    ASSERT_TRUE(lattice.isHeldYaw());
    EXPECT_EQ(lattice.priorExpansions(), without.expansions());
    EXPECT_GT(lattice.expansions(), 0u);  // the yaw search's turns
    EXPECT_LE(lattice.expansions() + lattice.priorExpansions(), 2 * without.expansions());
    const Trajectory t = *lattice.getTrajectory();
    EXPECT_EQ(t.cost(lattice.getRho()), without.getTrajectory()->cost(without.getRho()));
    EXPECT_EQ(t.maxYawRate(), 0.0);
    EXPECT_TRUE(DenseMotionOracle(scene.compoundBody(), scene.obstacles, nullptr, 1e-3).collisionFree(t));
    EXPECT_TRUE(planning.pdef->getSolutionPath()->check());
    // the same problem again: the same solution, from the held search
    ASSERT_EQ(planning.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(lattice.getTrajectory()->cost(lattice.getRho()), t.cost(lattice.getRho()));

    // anytime: the held plan is the first solution; the yaw search, stopped by its budget before it
    // finds a cheaper one, leaves it standing, also for a solve() of the same problem again
    const auto any = flatlattice::makeScenePlanning(scene, "", {{"anytime", "1"}, {"max_expansions", "2000"}});
    std::vector<double> published;
    any.pdef->setIntermediateSolutionCallback([&](const ob::Planner *, const std::vector<const ob::State *> &,
                                                  const ob::Cost cost) { published.push_back(cost.value()); });
    any.planner->setup();
    ASSERT_EQ(any.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    auto &anytime = dynamic_cast<LatticePlanner &>(*any.planner);
    ASSERT_EQ(published.size(), 1u);
    EXPECT_EQ(published[0], t.cost(lattice.getRho()));
    EXPECT_EQ(anytime.getTrajectory()->cost(anytime.getRho()), published[0]);
    EXPECT_EQ(anytime.expansions(), 2000u);
    ASSERT_EQ(any.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(anytime.getTrajectory()->cost(anytime.getRho()), published[0]);
}

TEST(YawPlanning, WhereTheHeldPlanDoesNotAnswerTheYawSearchsIsTheOneItMakesAlone)
{
    // the slot passable only turned (the held search finds nothing), and the frame's window at
    // epsilon 2 (the held plan, 5,875, lies above twice the start's bound): the yaw search's plan
    // and expansions are those it makes without the held search beside it
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const std::vector<std::pair<Scene, std::string>> cases{{Scene::load(kSlot), "5"}, {frameWithYaw(), "2"}};
    for (const auto &[scene, epsilon] : cases)
    {
        double costs[2];
        unsigned long long expansions[2], prior[2];
        for (int held = 0; held < 2; ++held)
        {
            const auto planning = flatlattice::makeScenePlanning(
                scene, "", {{"anytime", "0"}, {"epsilon", epsilon}, {"held_yaw", held == 1 ? "1" : "0"}});
            planning.planner->setup();
            ASSERT_EQ(planning.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
            auto &lattice = dynamic_cast<LatticePlanner &>(*planning.planner);
            costs[held] = lattice.getTrajectory()->cost(lattice.getRho());
            expansions[held] = lattice.expansions();
            prior[held] = lattice.priorExpansions();
            EXPECT_GT(lattice.getTrajectory()->maxYawRate(), 0.0);
        }
        EXPECT_EQ(costs[1], costs[0]) << epsilon;
        EXPECT_EQ(expansions[1], expansions[0]) << epsilon;
        EXPECT_EQ(prior[0], 0u);
        EXPECT_GT(prior[1], 0u);
    }
}

TEST(YawPlanning, ASolveThatAnExceptionEndsBetweenTurnsGoesOnUnpausedNextTime)
{
    // the intermediate-solution callback throws at the held plan: the next solve() of the problem
    // runs the yaw search on to its budget (not paused where the turns left it), the held plan
    // standing
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const auto any = flatlattice::makeScenePlanning(frameWithYaw(), "", {{"anytime", "1"}, {"max_expansions", "1000"}});
    bool thrown = false;
    any.pdef->setIntermediateSolutionCallback(
        [&](const ob::Planner *, const std::vector<const ob::State *> &, const ob::Cost)
        {
            if (!thrown)
            {
                thrown = true;
                throw std::runtime_error("a callback that throws");
            }
        });
    any.planner->setup();
    EXPECT_THROW(any.planner->solve(ob::plannerNonTerminatingCondition()), std::runtime_error);
    auto &lattice = dynamic_cast<LatticePlanner &>(*any.planner);
    EXPECT_LT(lattice.expansions(), 1000u);
    ASSERT_EQ(any.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(lattice.expansions(), 1000u);
    EXPECT_EQ(lattice.getTrajectory()->maxYawRate(), 0.0);  // the held plan
}

TEST(YawPlanning, AYawSearchStoppedWithoutAPlanAnswersWithTheHeldPlanAboveTheBound)
{
    // the frame's window at epsilon 2 without shots: the held plan (after 3,411 expansions) lies
    // above twice the start's bound; the yaw search, which needs 8,066, stops at 3,500 without one:
    // the held plan is the solution, exact, without the epsilon bound
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const auto planning = flatlattice::makeScenePlanning(
        frameWithYaw(), "",
        {{"anytime", "0"}, {"epsilon", "2"}, {"analytic_expansion", "0"}, {"max_expansions", "3500"}});
    planning.planner->setup();
    ASSERT_EQ(planning.planner->solve(ob::plannerNonTerminatingCondition()), ob::PlannerStatus::EXACT_SOLUTION);
    auto &lattice = dynamic_cast<LatticePlanner &>(*planning.planner);
    EXPECT_EQ(lattice.expansions(), 3500u);
    EXPECT_EQ(lattice.priorExpansions(), 3411u);
    EXPECT_EQ(lattice.getTrajectory()->maxYawRate(), 0.0);
    const Scene scene = frameWithYaw();
    EXPECT_TRUE(DenseMotionOracle(scene.compoundBody(), scene.obstacles, nullptr, 1e-3)
                    .collisionFree(*lattice.getTrajectory()));
}
