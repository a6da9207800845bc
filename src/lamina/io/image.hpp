#pragma once
/// PNG files of an Image (core/image.hpp). The encoder uses fixed libpng settings, so the
/// same pixels always give the same bytes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lamina/core/image.hpp"

namespace lamina {

/// The image as PNG bytes (8-bit RGB, no interlace, no timestamps).
std::string encode_png(const Image& image);
/// Writes the image as a PNG file atomically. Throws Error(Io) on failure.
void write_png(const std::filesystem::path& path, const Image& image);
/// Reads an 8-bit (or 16-bit, reduced) RGB or RGBA PNG; alpha is dropped. Throws
/// Error(MissingInput) if the file is absent, Error(Io) if it is not a readable PNG.
Image read_png(const std::filesystem::path& path);

}  // namespace lamina
