// Versions of the libraries and compiler armtune was built with, for reports.
#pragma once

#include <nlohmann/json.hpp>

namespace armtune {

nlohmann::json LibraryVersions();

}  // namespace armtune
