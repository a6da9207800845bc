#pragma once
/// Files that appear whole or not at all: written to a temporary beside the target, flushed
/// to disk and renamed over it. A crash leaves the old file (or none), never half a file.
#include <filesystem>
#include <string>
#include <string_view>

namespace lamina {

/// Writes `bytes` to `path` atomically. Throws Error(Io) naming the path on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// Appends one line (a newline is added) to `path` and flushes it to disk.
void append_line(const std::filesystem::path& path, std::string_view line);

/// Reads a whole file. Throws Error(MissingInput) if it does not exist, Error(Io) otherwise.
std::string read_file(const std::filesystem::path& path);

}  // namespace lamina
