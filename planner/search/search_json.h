// JSON form of search results and manoeuvre parameters (the `spingrasp search` output, the
// `simulate --params` input, and what workers send back). Field names are a stable interface.
#pragma once

#include <nlohmann/json.hpp>

#include "planner/search/global_search.h"

namespace spingrasp {

nlohmann::json ToJson(const StartOutcome& s);
nlohmann::json ToJson(const SearchResult& r);
/// Inverse of ToJson(StartOutcome); throws std::invalid_argument naming the missing/bad field.
StartOutcome StartOutcomeFromJson(const nlohmann::json& j);

/// {"phi_deg": [3], "spin_deg_s": x, "p1": [...], "p3": [...] (optional), "interior_points": m (optional)}
ManeuverParameters ManeuverParametersFromJson(const nlohmann::json& j, const std::string& origin);
nlohmann::json ToJson(const ManeuverParameters& p);

/// Parses a SolveStatus name as written by ToString(SolveStatus).
SolveStatus SolveStatusFromString(const std::string& name);
/// A stabilisation's status as the search JSON writes it: ToString(SolveStatus), or "not_planned" for
/// one that was not attempted; and its inverse (std::invalid_argument for any other name).
std::string StabilisationStatusName(const std::optional<SolveStatus>& status);
std::optional<SolveStatus> StabilisationStatusFromString(const std::string& name);

}  // namespace spingrasp
