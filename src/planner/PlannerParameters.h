/// @file PlannerParameters.h
/// @brief The table of LatticePlanner's parameters (internal header).
///
/// Each row ties a field of LatticePlannerSettings to its declared OMPL parameter: the name, how
/// its value is written as text, its range suggestion, its check and whether changing it starts
/// the search afresh. LatticePlanner declares one parameter per row, its typed setters and
/// setSettings() check through the rows, so a new setting is one field and one row.
#pragma once

#include "flatlattice/planner/LatticePlannerSettings.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace flatlattice::detail
{
    /// How a parameter's value reads and writes as text (OMPL's ParamSet holds text).
    enum class ParameterText
    {
        Real,   ///< a number in C locale notation ("0.25", "1e3"); written back exactly
        Limit,  ///< a number, or "inf" for unset
        Count,  ///< a whole number in 0..UINT_MAX, parsed in full ("2.9" and "3e30" are refused)
        Flag,   ///< 0/1, true/false, t/f, yes/no, on/off (any case); written "0" or "1"
        Choice  ///< a whole number, one of those the check allows
    };

    /// What a check may need beyond the value.
    struct ParameterContext
    {
        unsigned int spaceOrder{1};  ///< the state space's order (1 for a RealVectorStateSpace)
    };

    struct PlannerParameter
    {
        const char *name;
        ParameterText text;
        const char *rangeSuggestion;  ///< OMPL's range suggestion ("low:step:high" or "a,b")
        /// The field's value; nullopt for an optional field left unset.
        std::optional<double> (*field)(const LatticePlannerSettings &);
        /// The value reported by the getter and the parameter (an unset field's default).
        double (*reported)(const LatticePlannerSettings &);
        void (*assign)(LatticePlannerSettings &, double);
        /// Throws std::invalid_argument naming the parameter when the value is out of its range.
        void (*check)(const ParameterContext &, const char *name, double);
        /// False for the settings a second solve() may take without starting afresh.
        bool restartsSearch;
    };

    /// Every parameter, in the order of LatticePlannerSettings' fields.
    const std::vector<PlannerParameter> &plannerParameters();
    /// The row named `name`; std::logic_error for a name without one (a programming error).
    const PlannerParameter &plannerParameter(std::string_view name);

    /// The value of `text` for the parameter (surrounding blanks ignored); std::invalid_argument
    /// naming the parameter when it is not of the parameter's kind. The range is the check's.
    double parseParameter(const PlannerParameter &parameter, const std::string &text);
    /// The text of a value, which parseParameter() reads back to the same value.
    std::string formatParameter(const PlannerParameter &parameter, double value);
}  // namespace flatlattice::detail
