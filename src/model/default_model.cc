// Where the shipped default model lives (see model.h).
#include <cstdlib>

#include "wristcompass/model.h"

namespace wc {

std::string DefaultModelPath() {
  const char* env = std::getenv("WRISTCOMPASS_MODEL");
  if (env && *env) return env;
  return WC_DEFAULT_MODEL;
}

}  // namespace wc
