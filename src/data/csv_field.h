// How the WristCompass CSV writes a text field (shared/spec/wristcompass-csv.md):
// quoted when it holds a comma, a quote or a line break, or starts or ends with
// a space or tab; quotes doubled inside. Internal to the library; one
// definition for every writer of the format (the sequence CSV, rotation CSVs).
#pragma once

#include <string>
#include <string_view>

namespace wc {

void AppendCsvField(std::string* out, std::string_view s);

}  // namespace wc
