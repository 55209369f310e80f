#pragma once
// Files of the reference study that tests hold the code to: `../shared/reference/` beside the checkout,
// or the directory DEMCAL_REFERENCE_DIR names (a checkout elsewhere).
#include <cstdlib>
#include <string>

namespace demcal::testing {

inline std::string reference_file(const std::string& name) {
  if (const char* dir = std::getenv("DEMCAL_REFERENCE_DIR"); dir != nullptr && *dir != '\0')
    return std::string(dir) + "/" + name;
  return std::string(DEMCAL_SOURCE_DIR) + "/../shared/reference/" + name;
}

}  // namespace demcal::testing
