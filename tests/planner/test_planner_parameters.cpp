// The table of LatticePlanner's parameters: every row a declared parameter and a documented field,
// and the three ways to set one (by name, by its typed setter, through setSettings) agreeing on
// what they accept, what they refuse and what the planner then reports.
#include "TestUtil.h"
#include "flatlattice/ompl/FlatStateSpace.h"
#include "flatlattice/planner/LatticePlanner.h"
#include "planner/PlannerParameters.h"

#include <gtest/gtest.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>

using flatlattice::FlatLimits;
using flatlattice::FlatStateSpace;
using flatlattice::LatticePlanner;
using flatlattice::LatticePlannerSettings;
namespace detail = flatlattice::detail;
namespace ob = ompl::base;

namespace
{
    /// A planner on a 3-D jerk space (every parameter applies there).
    std::unique_ptr<LatticePlanner> jerkPlanner()
    {
        auto space = std::make_shared<FlatStateSpace>(3, 3, FlatLimits{2.0, 2.0, 4.0});
        return std::make_unique<LatticePlanner>(std::make_shared<ob::SpaceInformation>(space));
    }

    /// Values to try on every parameter: valid for some, invalid for others, malformed for all.
    const std::vector<std::string> kCandidates{"nan", "-1",  "0",   "0.5",   "1",   "2",     "3",   "50",  "51",
                                               "180", "181", "inf", "-inf",  "1e9", "abc",   "",    "2.9", "4294967296",
                                               "+2",  " 7 ", "yes", "1e400", "0,5", "10001", "1e-5"};

    /// The message of what f throws, "" when it throws nothing.
    template <class F>
    std::string refusal(F &&f)
    {
        return flatlattice::test::messageOf<std::exception>(std::forward<F>(f));
    }

    /// ParamSet logs each refusal; these tests make hundreds on purpose.
    struct QuietLog
    {
        QuietLog() : level(ompl::msg::getLogLevel()) { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); }
        ~QuietLog() { ompl::msg::setLogLevel(level); }
        ompl::msg::LogLevel level;
    };
}  // namespace

TEST(PlannerParameters, EveryRowIsADeclaredParameterAndEveryParameterARow)
{
    const auto planner = jerkPlanner();
    std::map<std::string, std::string> declared;
    planner->params().getParams(declared);
    std::set<std::string> rows;
    for (const auto &p : detail::plannerParameters())
    {
        EXPECT_TRUE(rows.insert(p.name).second) << "two rows named " << p.name;
        EXPECT_TRUE(declared.count(p.name)) << p.name << " is not declared";
        EXPECT_EQ(planner->params()[p.name].getRangeSuggestion(), p.rangeSuggestion) << p.name;
        EXPECT_EQ(&detail::plannerParameter(p.name), &p);
    }
    EXPECT_EQ(rows.size(), declared.size());
    EXPECT_THROW(detail::plannerParameter("no_such_parameter"), std::logic_error);
}

TEST(PlannerParameters, EveryParameterIsDocumentedInTheSettingsHeader)
{
    std::ifstream in(std::string(FLATLATTICE_SOURCE_DIR) + "/include/flatlattice/planner/LatticePlannerSettings.h");
    ASSERT_TRUE(in);
    std::stringstream text;
    text << in.rdbuf();
    for (const auto &p : detail::plannerParameters())
        EXPECT_NE(text.str().find("[" + std::string(p.name) + "]"), std::string::npos)
            << p.name << " has no [" << p.name << "] in LatticePlannerSettings.h";
}

TEST(PlannerParameters, ByNameAndThroughSetSettingsAcceptAndRefuseAlike)
{
    const QuietLog quiet;
    for (const auto &p : detail::plannerParameters())
    {
        int refused = 0;
        for (const std::string &text : kCandidates)
        {
            SCOPED_TRACE(std::string(p.name) + " = '" + text + "'");
            const auto byName = jerkPlanner();
            const bool acceptedByName = byName->params().setParam(p.name, text);

            // the same value through the settings struct
            const auto bySettings = jerkPlanner();
            const std::string parseError = refusal([&] { detail::parseParameter(p, text); });
            bool acceptedBySettings = false;
            if (parseError.empty())
            {
                LatticePlannerSettings settings = bySettings->settings();
                const double value = detail::parseParameter(p, text);
                p.assign(settings, value);
                const std::optional<double> held = p.field(settings);
                if (!(held == value || (std::isnan(value) && held && std::isnan(*held))))
                {
                    // a value the field cannot hold (7 for a norm of 0 or 2): by name it is refused
                    EXPECT_FALSE(acceptedByName);
                    ++refused;
                    continue;
                }
                const std::string error = refusal([&] { bySettings->setSettings(settings); });
                acceptedBySettings = error.empty();
                if (!acceptedBySettings)
                {
                    EXPECT_NE(error.find(p.name), std::string::npos) << "the refusal does not name it: " << error;
                }
            }
            else
            {
                EXPECT_NE(parseError.find(p.name), std::string::npos) << parseError;
            }
            EXPECT_EQ(acceptedByName, acceptedBySettings);
            refused += acceptedByName ? 0 : 1;
            if (acceptedByName && acceptedBySettings)
            {
                EXPECT_EQ(byName->params().getParam(p.name)->getValue(),
                          bySettings->params().getParam(p.name)->getValue());
                // what is reported reads back as itself
                const std::string shown = byName->params().getParam(p.name)->getValue();
                EXPECT_TRUE(byName->params().setParam(p.name, shown)) << shown;
                EXPECT_EQ(byName->params().getParam(p.name)->getValue(), shown);
            }
        }
        // malformed text at least ("abc"), and a value out of range for all but the flags
        EXPECT_GE(refused, p.text == detail::ParameterText::Flag ? 1 : 2) << p.name;
    }
}

TEST(PlannerParameters, EachTypedSetterSetsItsOwnParameter)
{
    // a value valid for each (none the default), through the setter OMPL's idiom gives it
    const std::map<std::string, std::function<void(LatticePlanner &)>> setters{
        {"order", [](LatticePlanner &p) { p.setOrder(3); }},
        {"tau", [](LatticePlanner &p) { p.setTau(0.25); }},
        {"u_max", [](LatticePlanner &p) { p.setUMax(1.5); }},
        {"u_max_z", [](LatticePlanner &p) { p.setUMaxZ(1.25); }},
        {"u_samples", [](LatticePlanner &p) { p.setUSamples(2); }},
        {"rho", [](LatticePlanner &p) { p.setRho(7.5); }},
        {"epsilon", [](LatticePlanner &p) { p.setEpsilon(2.5); }},
        {"v_max", [](LatticePlanner &p) { p.setVMax(3.5); }},
        {"a_max", [](LatticePlanner &p) { p.setAMax(4.5); }},
        {"j_max", [](LatticePlanner &p) { p.setJMax(5.5); }},
        {"limit_norm", [](LatticePlanner &p) { p.setLimitNorm(0); }},
        {"thrust_min", [](LatticePlanner &p) { p.setThrustMin(3.0); }},
        {"thrust_max", [](LatticePlanner &p) { p.setThrustMax(24.0); }},
        {"tilt_max", [](LatticePlanner &p) { p.setTiltMax(65.0); }},
        {"body_rate_max", [](LatticePlanner &p) { p.setBodyRateMax(6.0); }},
        {"yaw_rate_max", [](LatticePlanner &p) { p.setYawRateMax(1.5); }},
        {"yaw_samples", [](LatticePlanner &p) { p.setYawSamples(2); }},
        {"goal_yaw_tolerance", [](LatticePlanner &p) { p.setGoalYawTolerance(0.25); }},
        {"fov_half_angle", [](LatticePlanner &p) { p.setFovHalfAngle(35.0); }},
        {"fov_min_speed", [](LatticePlanner &p) { p.setFovMinSpeed(1.25); }},
        {"goal_velocity_tolerance", [](LatticePlanner &p) { p.setGoalVelocityTolerance(0.75); }},
        {"goal_acceleration_tolerance", [](LatticePlanner &p) { p.setGoalAccelerationTolerance(1.75); }},
        {"goal_position_norm", [](LatticePlanner &p) { p.setGoalPositionNorm(0); }},
        {"anytime", [](LatticePlanner &p) { p.setAnytime(false); }},
        {"anytime_factor", [](LatticePlanner &p) { p.setAnytimeFactor(0.3); }},
        {"reuse_solution", [](LatticePlanner &p) { p.setReuseSolution(true); }},
        {"hierarchical", [](LatticePlanner &p) { p.setHierarchical(true); }},
        {"hierarchical_patience", [](LatticePlanner &p) { p.setHierarchicalPatience(4.0); }},
        {"hierarchical_share", [](LatticePlanner &p) { p.setHierarchicalShare(0.35); }},
        {"geodesic_bound", [](LatticePlanner &p) { p.setGeodesicBound(true); }},
        {"held_yaw", [](LatticePlanner &p) { p.setHeldYaw(false); }},
        {"analytic_expansion", [](LatticePlanner &p) { p.setAnalyticExpansion(false); }},
        {"max_expansions", [](LatticePlanner &p) { p.setMaxExpansions(4321); }},
        {"max_states", [](LatticePlanner &p) { p.setMaxStates(8765); }},
        {"collision_samples", [](LatticePlanner &p) { p.setCollisionSamples(9); }},
        {"path_resolution", [](LatticePlanner &p) { p.setPathResolution(0.03); }},
        {"threads", [](LatticePlanner &p) { p.setThreads(p.getThreads() == 3 ? 5 : 3); }},
    };
    ASSERT_EQ(setters.size(), detail::plannerParameters().size());
    // the defaults of u_max, u_max_z and rho follow the limits, tau and u_max
    const std::set<std::string> derived{"u_max", "u_max_z", "rho"};
    const std::set<std::string> follows{"tau", "u_max", "v_max", "a_max", "j_max"};
    std::map<std::string, std::string> defaults;
    jerkPlanner()->params().getParams(defaults);
    for (const auto &[name, set] : setters)
    {
        const auto planner = jerkPlanner();
        set(*planner);
        std::map<std::string, std::string> now;
        planner->params().getParams(now);
        for (const auto &[other, value] : now)
        {
            if (other == name)
            {
                EXPECT_TRUE(name == "order" || value != defaults.at(other)) << name << " did not change";
            }
            else if (!(derived.count(other) && follows.count(name)))
            {
                EXPECT_EQ(value, defaults.at(other)) << "setting " << name << " changed " << other;
            }
        }
    }
}

TEST(PlannerParameters, SetSettingsSetsNothingWhenAFieldIsRefused)
{
    const auto planner = jerkPlanner();
    const LatticePlannerSettings before = planner->settings();
    LatticePlannerSettings settings = before;
    settings.tau = 0.5;
    settings.maxExpansions = 0;  // refused
    EXPECT_THROW(
        {
            try
            {
                planner->setSettings(settings);
            }
            catch (const ompl::Exception &e)
            {
                EXPECT_NE(std::string(e.what()).find("max_expansions"), std::string::npos) << e.what();
                throw;
            }
        },
        ompl::Exception);
    EXPECT_EQ(planner->getTau(), before.tau);
    EXPECT_EQ(planner->getMaxExpansions(), before.maxExpansions);
    // an unset optional stays unset, a set one is checked
    settings = before;
    settings.rho = -1.0;
    EXPECT_THROW(planner->setSettings(settings), ompl::Exception);
    settings.rho.reset();
    planner->setSettings(settings);
    EXPECT_FALSE(planner->settings().rho.has_value());
}

TEST(PlannerParameters, TextReadsBackExactly)
{
    const auto &real = detail::plannerParameter("tau");
    for (const double v : {0.2, 0.1 + 0.2, 1e-300, 123456.789, 5e-324, std::numeric_limits<double>::max()})
        EXPECT_EQ(detail::parseParameter(real, detail::formatParameter(real, v)), v);
    EXPECT_EQ(detail::formatParameter(real, 0.25), "0.25");
    const auto &limit = detail::plannerParameter("thrust_max");
    EXPECT_EQ(detail::formatParameter(limit, std::numeric_limits<double>::infinity()), "inf");
    EXPECT_TRUE(std::isinf(detail::parseParameter(limit, "inf")));
    EXPECT_TRUE(std::isinf(detail::parseParameter(limit, "Infinity")));
    EXPECT_TRUE(std::isinf(detail::parseParameter(limit, "1e400")));  // beyond a double: infinite
    const auto &count = detail::plannerParameter("max_expansions");
    EXPECT_EQ(detail::parseParameter(count, detail::formatParameter(count, 4294967295.0)), 4294967295.0);
}

TEST(PlannerParameters, TextIsReadInFullOrRefused)
{
    const auto refusedText = [](const char *name, const std::string &text)
    {
        const std::string error = refusal([&] { detail::parseParameter(detail::plannerParameter(name), text); });
        return !error.empty() && error.find(name) != std::string::npos;
    };
    EXPECT_EQ(detail::parseParameter(detail::plannerParameter("tau"), "  0.25\t"), 0.25);
    EXPECT_EQ(detail::parseParameter(detail::plannerParameter("tau"), "+2"), 2.0);
    EXPECT_TRUE(refusedText("tau", "0,5"));   // a decimal comma is not read as 0
    EXPECT_TRUE(refusedText("tau", "0.5s"));  // nor trailing text dropped
    EXPECT_TRUE(refusedText("tau", ""));
    EXPECT_TRUE(refusedText("max_expansions", "2.9"));  // not read as 2
    EXPECT_TRUE(refusedText("max_expansions", "3e30"));
    EXPECT_TRUE(refusedText("max_expansions", "-1"));  // not 4294967295
    EXPECT_TRUE(refusedText("max_expansions", "4294967296"));
    EXPECT_TRUE(refusedText("anytime", "maybe"));  // OMPL would read any other word as true
    EXPECT_EQ(detail::parseParameter(detail::plannerParameter("anytime"), "Off"), 0.0);
    EXPECT_EQ(detail::parseParameter(detail::plannerParameter("anytime"), "TRUE"), 1.0);
    EXPECT_TRUE(refusedText("limit_norm", "2.0"));
    EXPECT_EQ(detail::parseParameter(detail::plannerParameter("limit_norm"), "-3"), -3.0);  // (the check refuses)
}

TEST(PlannerParameters, OnlyTheDocumentedSettingsKeepTheSearch)
{
    // LatticePlanner.h: "max_expansions, max_states, hierarchical_patience and path_resolution may
    // be changed in between" two solve() calls (order cannot change: it is the space's)
    std::set<std::string> keeps;
    for (const auto &p : detail::plannerParameters())
        if (!p.restartsSearch)
            keeps.insert(p.name);
    EXPECT_EQ(keeps, (std::set<std::string>{"order", "max_expansions", "max_states", "hierarchical_patience",
                                            "path_resolution"}));
}

TEST(PlannerParameters, ThreadsAreOneToSixtyFourAndDefaultToTheHardware)
{
    QuietLog quiet;
    const auto planner = jerkPlanner();
    const unsigned int hardware = std::thread::hardware_concurrency();
    EXPECT_EQ(planner->getThreads(), hardware == 0 ? 1u : std::min(hardware, LatticePlannerSettings::kMaxThreads));
    for (const unsigned int n : {0u, 65u, 1000000u})
    {
        const std::string error = refusal([&] { planner->setThreads(n); });
        EXPECT_NE(error.find("threads"), std::string::npos) << n << ": " << error;
    }
    EXPECT_FALSE(planner->params().setParam("threads", "2.5"));
    planner->setThreads(64);
    EXPECT_EQ(planner->getThreads(), 64u);
    planner->setThreads(1);
    EXPECT_EQ(planner->params().getParam("threads")->getValue(), "1");
}
