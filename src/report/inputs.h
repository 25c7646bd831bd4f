// Reading the JSON documents a report is drawn from: `wristcompass eval --json`
// (back into an EvalReport) and `wristcompass ablate --json` (an AblationReport).
#pragma once

#include <string>

#include "wristcompass/ablate.h"
#include "wristcompass/eval.h"

namespace wc {

// null numbers (how the writers store NaN) read back as NaN. Per-frame arrays
// are optional (`eval --no-frames`); when present they must have equal lengths.
bool ReadEvalReportJson(const std::string& path, EvalReport* report, std::string* error);
bool ReadAblationJson(const std::string& path, AblationReport* report, std::string* error);

}  // namespace wc
