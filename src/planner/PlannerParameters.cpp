#include "planner/PlannerParameters.h"

#include "core/Validate.h"
#include "flatlattice/planner/LatticePlanner.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace flatlattice::detail
{
    namespace
    {
        using S = LatticePlannerSettings;
        using Text = ParameterText;
        using Context = ParameterContext;
        constexpr bool kRestarts = true;  // changing it starts the search afresh
        constexpr bool kKeeps = false;    // a second solve() continues with it

        /// A field of the settings as a double, and back.
        template <auto Member>
        std::optional<double> read(const S &s)
        {
            const auto &f = s.*Member;
            if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::optional<double>>)
                return f;
            else
                return static_cast<double>(f);
        }
        template <auto Member>
        void write(S &s, double v)
        {
            auto &f = s.*Member;
            using F = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<F, bool>)
                f = v != 0.0;
            else if constexpr (std::is_same_v<F, std::optional<double>>)
                f = v;
            else
                f = static_cast<F>(v);
        }
        template <auto Member>
        double reportField(const S &s)
        {
            return *read<Member>(s);
        }

        /// limits[M], the limit of derivative M.
        template <unsigned int M>
        std::optional<double> readLimit(const S &s)
        {
            return s.limits[M];
        }
        template <unsigned int M>
        void writeLimit(S &s, double v)
        {
            s.limits[M] = v;
        }
        template <unsigned int M>
        double reportLimit(const S &s)
        {
            return s.limits[M];
        }

        /// A row for a plain field (reported as it is).
        template <auto Member>
        PlannerParameter row(const char *name, Text text, const char *range,
                             void (*check)(const Context &, const char *, double), bool restarts = kRestarts)
        {
            return {name, text, range, &read<Member>, &reportField<Member>, &write<Member>, check, restarts};
        }
        template <unsigned int M>
        PlannerParameter limitRow(const char *name, const char *range,
                                  void (*check)(const Context &, const char *, double))
        {
            return {name, Text::Real, range, &readLimit<M>, &reportLimit<M>, &writeLimit<M>, check, kRestarts};
        }

        void positive(const Context &, const char *name, double v)
        {
            requirePositive(name, v);
        }
        void nonNegative(const Context &, const char *name, double v)
        {
            requireNonNegative(name, v);
        }
        void positiveOrUnset(const Context &, const char *name, double v)
        {
            if (std::isnan(v) || v <= 0.0)
                fail(name, "> 0 (infinity: unset)", v);
        }
        void toleranceOrFree(const Context &, const char *name, double v)
        {
            if (std::isnan(v) || v < 0.0)
                fail(name, ">= 0 (infinite: free)", v);
        }
        void flag(const Context &, const char *name, double v)
        {
            if (v != 0.0 && v != 1.0)
                fail(name, "0 or 1", v);
        }
        void atLeastOne(const Context &, const char *name, double v)
        {
            if (!(v >= 1.0))
                fail(name, ">= 1", v);
        }
        void normChoice(const Context &, const char *name, double v)
        {
            if (v != 0.0 && v != 2.0)
                fail(name, "0 (per axis) or 2 (Euclidean)", v);
        }

        std::vector<PlannerParameter> makeTable()
        {
            return {
                row<&S::order>(
                    "order", Text::Count, "1:4",
                    [](const Context &c, const char *name, double v)
                    {
                        requireRange(name, static_cast<long long>(v), 1, kMaxOrder);
                        if (v != c.spaceOrder)
                            fail(name, "the state space's order " + std::to_string(c.spaceOrder), v);
                    },
                    kKeeps),
                row<&S::tau>("tau", Text::Real, "0.01:0.01:10.0", positive),
                {"u_max", Text::Real, "0.1:0.1:1000.0", &read<&S::uMax>, [](const S &s) { return inputBound(s); },
                 &write<&S::uMax>, positive, kRestarts},
                {"u_max_z", Text::Real, "0.1:0.1:1000.0", &read<&S::uMaxZ>,
                 [](const S &s) { return s.uMaxZ ? *s.uMaxZ : inputBound(s); }, &write<&S::uMaxZ>, positive, kRestarts},
                row<&S::uSamples>("u_samples", Text::Count, "1:10",
                                  [](const Context &, const char *name, double v)
                                  { requireRange(name, static_cast<long long>(v), 1, 50); }),
                {"rho", Text::Real, "0.0:1.0:100000.0", &read<&S::rho>, [](const S &s) { return timeWeight(s); },
                 &write<&S::rho>, nonNegative, kRestarts},
                row<&S::epsilon>("epsilon", Text::Real, "0.0:0.5:10.0",
                                 [](const Context &, const char *name, double v)
                                 {
                                     requireFinite(name, v);
                                     if (v != 0.0 && v < 1.0)
                                         fail(name, ">= 1, or 0 for Dijkstra", v);
                                 }),
                limitRow<1>("v_max", "0.1:0.1:100.0", positive),
                limitRow<2>("a_max", "0.1:0.1:100.0", positive),
                limitRow<3>("j_max", "0.1:0.1:1000.0", positive),
                {"limit_norm", Text::Choice, "0,2",
                 [](const S &s) -> std::optional<double> { return s.limitNorm == LimitNorm::Infinity ? 0.0 : 2.0; },
                 [](const S &s) { return s.limitNorm == LimitNorm::Infinity ? 0.0 : 2.0; },
                 [](S &s, double v) { s.limitNorm = v == 0.0 ? LimitNorm::Infinity : LimitNorm::Euclidean; },
                 normChoice, kRestarts},
                row<&S::thrustMin>("thrust_min", Text::Limit, "0.0:0.5:100.0", nonNegative),
                row<&S::thrustMax>("thrust_max", Text::Limit, "0.5:0.5:100.0", positiveOrUnset),
                row<&S::tiltMaxDeg>("tilt_max", Text::Limit, "1.0:1.0:180.0",
                                    [](const Context &, const char *name, double v)
                                    {
                                        if (!(v > 0.0 && (v <= 180.0 || std::isinf(v))))
                                            fail(name, "in (0, 180] degrees (infinity: unset)", v);
                                    }),
                row<&S::bodyRateMax>("body_rate_max", Text::Limit, "0.1:0.1:100.0",
                                     [](const Context &, const char *name, double v)
                                     {
                                         if (std::isnan(v) || v <= 0.0)
                                             fail(name, "> 0 rad/s (infinity: unset)", v);
                                     }),
                row<&S::yawRateMax>("yaw_rate_max", Text::Limit, "0.1:0.1:100.0",
                                    [](const Context &, const char *name, double v)
                                    {
                                        if (std::isnan(v) || v <= 0.0)
                                            fail(name, "> 0 rad/s (infinity: unset)", v);
                                    }),
                row<&S::yawSamples>("yaw_samples", Text::Count, "1:10",
                                    [](const Context &, const char *name, double v)
                                    { requireRange(name, static_cast<long long>(v), 1, 50); }),
                row<&S::fovHalfAngleDeg>("fov_half_angle", Text::Limit, "1.0:1.0:180.0",
                                         [](const Context &, const char *name, double v)
                                         {
                                             if (!(v > 0.0 && (v <= 180.0 || std::isinf(v))))
                                                 fail(name, "in (0, 180] degrees (infinity: unset)", v);
                                         }),
                row<&S::fovMinSpeed>("fov_min_speed", Text::Real, "0.0:0.1:100.0",
                                     [](const Context &, const char *name, double v) { requirePositive(name, v); }),
                row<&S::goalVelocityTolerance>("goal_velocity_tolerance", Text::Limit, "0.0:0.1:100.0",
                                               toleranceOrFree),
                row<&S::goalAccelerationTolerance>("goal_acceleration_tolerance", Text::Limit, "0.0:0.1:100.0",
                                                   toleranceOrFree),
                row<&S::goalYawTolerance>("goal_yaw_tolerance", Text::Limit, "0.0:0.1:3.2", toleranceOrFree),
                {"goal_position_norm", Text::Choice, "0,2",
                 [](const S &s) -> std::optional<double> { return s.goalPerAxis ? 0.0 : 2.0; },
                 [](const S &s) { return s.goalPerAxis ? 0.0 : 2.0; }, [](S &s, double v) { s.goalPerAxis = v == 0.0; },
                 normChoice, kRestarts},
                row<&S::anytime>("anytime", Text::Flag, "0,1", flag),
                row<&S::anytimeFactor>("anytime_factor", Text::Real, "0.1:0.1:0.9",
                                       [](const Context &, const char *name, double v)
                                       {
                                           if (!(v > 0.0 && v < 1.0))
                                               fail(name, "in (0, 1) (each round lowers epsilon)", v);
                                       }),
                row<&S::reuseSolution>("reuse_solution", Text::Flag, "0,1", flag),
                row<&S::hierarchical>("hierarchical", Text::Flag, "0,1", flag),
                row<&S::hierarchicalPatience>(
                    "hierarchical_patience", Text::Real, "0.0:1.0:1000.0",
                    [](const Context &, const char *name, double v)
                    {
                        if (std::isnan(v) || v < 0.0)
                            fail(name, ">= 0 (0: keep the prior to the end)", v);
                    },
                    kKeeps),
                row<&S::hierarchicalShare>("hierarchical_share", Text::Real, "0.01:0.01:1.0",
                                           [](const Context &, const char *name, double v)
                                           {
                                               if (!(v > 0.0 && v <= 1.0))
                                                   fail(name, "in (0, 1]", v);
                                           }),
                row<&S::geodesicBound>("geodesic_bound", Text::Flag, "0,1", flag),
                row<&S::heldYaw>("held_yaw", Text::Flag, "0,1", flag),
                row<&S::analyticExpansion>("analytic_expansion", Text::Flag, "0,1", flag),
                row<&S::maxExpansions>("max_expansions", Text::Count, "1:1000:100000000", atLeastOne, kKeeps),
                row<&S::maxStates>("max_states", Text::Count, "1:1000:1000000000", atLeastOne, kKeeps),
                row<&S::collisionSamples>(
                    "collision_samples", Text::Count, "0:1:1000",
                    [](const Context &, const char *name, double v)
                    { requireRange(name, static_cast<long long>(v), 0, LatticePlanner::kMaxCollisionSamples); }),
                row<&S::pathResolution>(
                    "path_resolution", Text::Real, "0.0:0.01:1.0",
                    [](const Context &, const char *name, double v)
                    {
                        requireNonNegative(name, v);
                        if (v > 0.0 && v < LatticePlanner::kMinPathResolution)
                            fail(name, "0 or >= " + std::to_string(LatticePlanner::kMinPathResolution) + " s", v);
                    },
                    kKeeps),
                row<&S::threads>("threads", Text::Count, "1:1:64",
                                 [](const Context &, const char *name, double v)
                                 { requireRange(name, static_cast<long long>(v), 1, S::kMaxThreads); }),
            };
        }

        std::string trimmed(const std::string &text)
        {
            const auto first = text.find_first_not_of(" \t");
            const auto last = text.find_last_not_of(" \t");
            return first == std::string::npos ? "" : text.substr(first, last - first + 1);
        }

        [[noreturn]] void refuse(const PlannerParameter &p, const std::string &what, const std::string &text)
        {
            throw std::invalid_argument("flatlattice: " + std::string(p.name) + " must be " + what + " (got '" +
                                        text.substr(0, 40) + "')");
        }

        /// A whole number with an optional sign, in full; clamped to +-1e18 (beyond any range).
        std::optional<long long> parseWhole(const std::string &t)
        {
            const std::size_t digitsFrom = !t.empty() && (t[0] == '-' || t[0] == '+') ? 1 : 0;
            if (t.size() == digitsFrom || t.size() > 20 ||
                t.find_first_not_of("0123456789", digitsFrom) != std::string::npos)
                return std::nullopt;
            const long double v = std::stold(t);  // exact below 2^64: the range test is exact
            return v > 1e18L    ? 1'000'000'000'000'000'000LL
                   : v < -1e18L ? -1'000'000'000'000'000'000LL
                                : static_cast<long long>(v);
        }

        std::optional<double> parseReal(const std::string &t)
        {
            // std::from_chars: C locale whatever the program's (strtod reads "0,5" under a German
            // locale), in full; it takes no '+', which a user may write
            const char *begin = t.data() + (!t.empty() && t[0] == '+' ? 1 : 0);
            const char *end = t.data() + t.size();
            double v = 0.0;
            const auto [stop, error] = std::from_chars(begin, end, v);
            if (begin == end || stop != end)
                return std::nullopt;
            if (error == std::errc::result_out_of_range)  // beyond a double: keep its sign and size
                return *begin == '-' ? -std::numeric_limits<double>::infinity()
                                     : std::numeric_limits<double>::infinity();
            if (error != std::errc())
                return std::nullopt;
            return v;
        }

        std::optional<bool> parseFlag(const std::string &t)
        {
            std::string lower;
            for (const char c : t)
                lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
            if (lower == "1" || lower == "true" || lower == "t" || lower == "yes" || lower == "on")
                return true;
            if (lower == "0" || lower == "false" || lower == "f" || lower == "no" || lower == "off")
                return false;
            return std::nullopt;
        }
    }  // namespace

    const std::vector<PlannerParameter> &plannerParameters()
    {
        static const std::vector<PlannerParameter> table = makeTable();
        return table;
    }

    const PlannerParameter &plannerParameter(std::string_view name)
    {
        for (const auto &p : plannerParameters())
            if (name == p.name)
                return p;
        throw std::logic_error("flatlattice: no planner parameter '" + std::string(name) + "'");
    }

    double parseParameter(const PlannerParameter &p, const std::string &text)
    {
        const std::string t = trimmed(text);
        switch (p.text)
        {
            case Text::Real:
            case Text::Limit:
                if (const auto v = parseReal(t))
                    return *v;
                refuse(p, p.text == Text::Limit ? "a number or inf" : "a number", t);
            case Text::Count:
            {
                const auto n = parseWhole(t);
                if (!n)
                    refuse(p, "a whole number", t);
                requireRange(p.name, *n, 0, std::numeric_limits<unsigned int>::max());
                return static_cast<double>(*n);
            }
            case Text::Choice:
                if (const auto n = parseWhole(t))
                    return static_cast<double>(*n);
                refuse(p, "a whole number", t);
            case Text::Flag:
                if (const auto b = parseFlag(t))
                    return *b ? 1.0 : 0.0;
                refuse(p, "0 or 1 (true/false, yes/no, on/off)", t);
        }
        throw std::logic_error("flatlattice: parseParameter: unknown text kind");
    }

    std::string formatParameter(const PlannerParameter &p, double value)
    {
        switch (p.text)
        {
            case Text::Real:
            case Text::Limit:
            {
                char buffer[32];
                const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest exact
                return error == std::errc() ? std::string(buffer, end) : std::string("nan");
            }
            case Text::Count:
                return std::to_string(static_cast<unsigned long long>(value));
            case Text::Choice:
                return std::to_string(static_cast<long long>(value));
            case Text::Flag:
                return value != 0.0 ? "1" : "0";
        }
        throw std::logic_error("flatlattice: formatParameter: unknown text kind");
    }
}  // namespace flatlattice::detail
