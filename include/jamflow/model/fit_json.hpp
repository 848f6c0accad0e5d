// fit.json: the serialised FitReport (docs/model.md, "Output files").
#pragma once

#include <nlohmann/json.hpp>

#include "jamflow/model/fitting.hpp"

namespace jamflow::model {

nlohmann::json to_json(const Param& p);  // {"value": v, "stderr": s}
nlohmann::json to_json(const FitReport& report);
// Reads what to_json wrote; throws std::runtime_error naming the missing/invalid key.
FitReport fit_report_from_json(const nlohmann::json& j);

}  // namespace jamflow::model
