#pragma once
/// File names with numbers in them (`layer1_00042.ply`), matched against a pattern without
/// std::regex, whose instantiations cost more to compile than the rest of a file.
#include <optional>
#include <string_view>
#include <vector>

namespace lamina {

/// The numbers in `name` if all of it has the shape of `pattern`, in the order they appear.
/// In the pattern, `{}` stands for one or more decimal digits, `{N}` for exactly N and
/// `{N,M}` for N to M; every other character stands for itself. A digit group must not be
/// followed by a digit or another group, so that matching it greedily is the only way.
/// A run of more than 9 digits never matches, so every number fits an int. A malformed
/// pattern throws std::invalid_argument.
std::optional<std::vector<int>> match_numbered(std::string_view name, std::string_view pattern);

}  // namespace lamina
