#include "lamina/render/video.hpp"

#include <csignal>
#include <cstdio>
#include <cstdlib>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"

namespace lamina::render {

std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

bool ffmpeg_available(const std::string& ffmpeg) {
  const std::string cmd = shell_quote(ffmpeg) + " -hide_banner -version >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

void encode_mp4(const std::vector<std::filesystem::path>& pngs, double fps,
                const std::filesystem::path& out, const std::string& ffmpeg,
                const std::filesystem::path& log) {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.6g", fps > 0 ? fps : 30.0);
  const std::string cmd =
      shell_quote(ffmpeg) + " -hide_banner -loglevel error -y -f image2pipe -c:v png -framerate " +
      rate + " -i - -c:v libx264 -pix_fmt yuv420p" + " -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -r " +
      rate + " " + shell_quote(out.string()) + " 2>" + shell_quote(log.string());
  // A dying ffmpeg must surface as an error here, not as SIGPIPE killing the process.
  void (*previous)(int) = std::signal(SIGPIPE, SIG_IGN);
  FILE* pipe = ::popen(cmd.c_str(), "w");
  if (!pipe) {
    std::signal(SIGPIPE, previous);
    throw Error(ErrorKind::Io, out.string(), "cannot start ffmpeg");
  }
  bool written = true;
  std::string failed_frame;
  try {
    for (const auto& png : pngs) {
      const std::string bytes = read_file(png);
      if (std::fwrite(bytes.data(), 1, bytes.size(), pipe) != bytes.size()) {
        written = false;
        failed_frame = png.string();
        break;
      }
    }
  } catch (...) {
    ::pclose(pipe);
    std::signal(SIGPIPE, previous);
    throw;
  }
  const int status = ::pclose(pipe);
  std::signal(SIGPIPE, previous);
  if (!written || status != 0)
    throw Error(ErrorKind::Io, out.string(),
                "ffmpeg failed" + (failed_frame.empty() ? "" : " at " + failed_frame) + "; see " +
                    log.string());
}

}  // namespace lamina::render
