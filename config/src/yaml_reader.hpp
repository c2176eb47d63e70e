#pragma once
// Kept so code written against the old internal header still builds: the strict YAML reader
// is public now (cellguard/config/yaml_reader.hpp, namespace config::yaml).
#include "cellguard/config/yaml_reader.hpp"

namespace cellguard::config::detail {

using yaml::Context;
using yaml::position;
using yaml::Position;
using yaml::Section;

}  // namespace cellguard::config::detail
