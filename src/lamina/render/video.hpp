#pragma once
/// The preview video: PNG frames piped to ffmpeg (an optional runtime tool, DESIGN §2).
#include <filesystem>
#include <string>
#include <vector>

namespace lamina::render {

/// Whether the program `ffmpeg` (a name on PATH or a path) can be started.
bool ffmpeg_available(const std::string& ffmpeg);

/// Encodes the PNG files, in order, as H.264 (yuv420p, sizes padded to even) at `fps` into
/// `out`, piping them to ffmpeg; ffmpeg's messages go to `log`. Throws Error(Io) if ffmpeg
/// fails or a frame cannot be read.
void encode_mp4(const std::vector<std::filesystem::path>& pngs, double fps,
                const std::filesystem::path& out, const std::string& ffmpeg,
                const std::filesystem::path& log);

/// `text` quoted for /bin/sh.
std::string shell_quote(const std::string& text);

}  // namespace lamina::render
