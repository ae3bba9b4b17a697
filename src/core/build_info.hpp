#pragma once
// Which build this is: "0.1.0 (git <describe>, <build type>)". Recorded in every resolved
// config, summary and checkpoint.
#include <string>

namespace granseg {

std::string build_version();

}  // namespace granseg
