#pragma once
/// The version and git hash this binary was built from.
#include <string>

namespace lamina {

std::string version();
std::string git_hash();

}  // namespace lamina
