// The version of libwristcompass; written into model files and reports.
#pragma once

namespace wc {
const char* Version();
}  // namespace wc
