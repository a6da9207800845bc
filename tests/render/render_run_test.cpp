#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/io/image.hpp"
#include "lamina/render/render_run.hpp"
#include "lamina/render/video.hpp"
#include "render/fixture.hpp"
#include "support/test_support.hpp"

namespace lamina::render {
namespace {

namespace fs = std::filesystem;

RenderOptions small() {
  RenderOptions o;
  o.width = 160;
  o.height = 120;
  return o;
}

TEST(RenderRun, FoldedTwoLayerSheetWithSphereMatchesGolden) {
  const auto dir = test::write_fixture_run("render_golden");
  std::ostringstream progress;
  RenderOptions opt = small();
  const RenderSummary s = render_run(dir, opt, progress);
  EXPECT_EQ(s.frames, 3);
  for (int f = 0; f <= 2; ++f)
    EXPECT_TRUE(fs::exists(dir / "render" / ("frame_0000" + std::to_string(f) + ".png")));
  EXPECT_NE(progress.str().find("3/3"), std::string::npos) << progress.str();
  for (int f : {0, 2}) {
    const Image img = read_png(dir / "render" / ("frame_0000" + std::to_string(f) + ".png"));
    EXPECT_EQ(test::compare_with_golden(img, "frame_0000" + std::to_string(f)), "");
  }
}

TEST(RenderRun, ProgressIsPlainLinesUnlessRedrawn) {
  const auto dir = test::write_fixture_run("render_progress");
  RenderOptions opt = small();
  std::ostringstream plain;
  render_run(dir, opt, plain);
  // Three frames: one line at each tenth reached, i.e. after every frame.
  EXPECT_EQ(plain.str(), "render: frames 1/3\nrender: frames 2/3\nrender: frames 3/3\n");
  opt.redraw_progress = true;
  std::ostringstream redrawn;
  render_run(dir, opt, redrawn);
  EXPECT_EQ(redrawn.str(), "\rrender: frames 1/3\rrender: frames 2/3\rrender: frames 3/3\n");
}

TEST(RenderRun, CutEdgesAreHighlighted) {
  const auto dir = test::write_fixture_run("render_cuts");
  std::ostringstream progress;
  render_run(dir, small(), progress);
  // Frame 1 still uses material 00000 (notch only); frame 2 has the cracks.
  const Image f1 = read_png(dir / "render" / "frame_00001.png");
  const Image f2 = read_png(dir / "render" / "frame_00002.png");
  const Color highlight = srgb8(230, 40, 20);
  EXPECT_GT(test::pixels_near(f2, highlight, 40), test::pixels_near(f1, highlight, 40) + 10);
}

TEST(RenderRun, WireframeDrawsEdgesOverTheFaces) {
  const auto dir = test::write_fixture_run("render_wire");
  std::ostringstream progress;
  RenderOptions opt = small();
  opt.frames = std::pair{0, 0};
  render_run(dir, opt, progress);
  const Image plain = read_png(dir / "render" / "frame_00000.png");
  opt.wireframe = true;
  render_run(dir, opt, progress);
  const Image wire = read_png(dir / "render" / "frame_00000.png");
  int changed = 0;
  for (std::size_t i = 0; i < plain.rgb.size(); ++i) changed += plain.rgb[i] != wire.rgb[i];
  EXPECT_GT(changed, 300);
  EXPECT_EQ(test::compare_with_golden(wire, "frame_00000_wireframe"), "");
}

TEST(RenderRun, OutputIsByteIdenticalForAnyThreadCount) {
  const auto dir = test::write_fixture_run("render_threads");
  std::ostringstream progress;
  RenderOptions opt = small();
  std::vector<std::string> bytes[2];
  for (int t : {1, 2}) {
    opt.threads = t;
    render_run(dir, opt, progress);
    for (int f = 0; f <= 2; ++f)
      bytes[t - 1].push_back(
          read_file(dir / "render" / ("frame_0000" + std::to_string(f) + ".png")));
  }
  EXPECT_EQ(bytes[0], bytes[1]);
}

TEST(RenderRun, FrameRangeRendersOnlyThoseFramesWithTheSameCamera) {
  const auto full = test::write_fixture_run("render_range_full");
  const auto part = test::write_fixture_run("render_range_part");
  std::ostringstream progress;
  render_run(full, small(), progress);
  RenderOptions opt = small();
  opt.frames = parse_frame_range("1:1");
  EXPECT_EQ(render_run(part, opt, progress).frames, 1);
  EXPECT_FALSE(fs::exists(part / "render" / "frame_00000.png"));
  EXPECT_EQ(read_file(part / "render" / "frame_00001.png"),
            read_file(full / "render" / "frame_00001.png"));
  opt.frames = parse_frame_range("7:9");
  try {
    render_run(part, opt, progress);
    FAIL() << "an empty range was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("0..2"), std::string::npos) << e.what();
  }
}

TEST(RenderRun, ParseFrameRange) {
  EXPECT_EQ(parse_frame_range("3:7"), std::pair(3, 7));
  EXPECT_EQ(parse_frame_range("4"), std::pair(4, 4));
  EXPECT_EQ(parse_frame_range("5:").first, 5);
  EXPECT_GE(parse_frame_range("5:").second, 99999);
  EXPECT_EQ(parse_frame_range(":2"), std::pair(0, 2));
  for (const char* bad : {"", ":", "a:b", "5:3", "-1:4", "1:2:3", "1.5"}) {
    try {
      parse_frame_range(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage) << bad;
    }
  }
}

TEST(RenderRun, MissingFolderOrSceneIsMissingInput) {
  std::ostringstream progress;
  const auto dir = test::fresh_dir("render_missing");
  for (const fs::path& p : {dir / "nope", dir}) {
    try {
      render_run(p, small(), progress);
      ADD_FAILURE() << "no throw for " << p;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::MissingInput) << e.what();
    }
  }
  // A scene but no frames.
  write_file_atomic(dir / "scene.resolved.json", "{}");
  try {
    render_run(dir, small(), progress);
    ADD_FAILURE() << "no throw without frames";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::MissingInput) << e.what();
  }
}

TEST(RenderRun, UnwritableOutputIsAnIoError) {
  const auto dir = test::write_fixture_run("render_unwritable");
  // A file where the render folder should go.
  write_file_atomic(dir / "render", "in the way");
  std::ostringstream progress;
  try {
    render_run(dir, small(), progress);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io) << e.what();
  }
}

TEST(RenderRun, Mp4HasOneVideoFramePerRenderedFrame) {
  // scripts/install-deps installs ffmpeg (with ffprobe): a machine without it is not set up,
  // and --mp4 untested must not pass as a skip.
  ASSERT_TRUE(ffmpeg_available("ffmpeg") && ffmpeg_available("ffprobe"))
      << "ffmpeg/ffprobe are not installed (run scripts/install-deps); --mp4 is untested";
  const auto dir = test::write_fixture_run("render_mp4");
  std::ostringstream progress;
  RenderOptions opt = small();
  opt.width = 161;  // odd: the encoder pads to even sizes
  opt.mp4 = (dir / "preview.mp4").string();
  const RenderSummary s = render_run(dir, opt, progress);
  ASSERT_TRUE(s.mp4) << progress.str();
  const auto probe = test::run_command(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,codec_name,pix_fmt,width,height,r_frame_rate -of default=nw=1 " +
      shell_quote(*opt.mp4));
  ASSERT_EQ(probe.exit_code, 0) << probe.err;
  EXPECT_NE(probe.out.find("nb_read_frames=3"), std::string::npos) << probe.out;
  EXPECT_NE(probe.out.find("codec_name=h264"), std::string::npos) << probe.out;
  EXPECT_NE(probe.out.find("pix_fmt=yuv420p"), std::string::npos) << probe.out;
  EXPECT_NE(probe.out.find("width=162"), std::string::npos) << probe.out;
  EXPECT_NE(probe.out.find("r_frame_rate=24/1"), std::string::npos) << probe.out;
}

TEST(RenderRun, Mp4WithoutFfmpegWarnsAndKeepsThePngs) {
  const auto dir = test::write_fixture_run("render_noffmpeg");
  std::ostringstream progress;
  RenderOptions opt = small();
  opt.mp4 = (dir / "preview.mp4").string();
  opt.ffmpeg = (dir / "no-such-ffmpeg").string();
  const RenderSummary s = render_run(dir, opt, progress);
  EXPECT_FALSE(s.mp4);
  EXPECT_EQ(s.frames, 3);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(progress.str().find("warning: ffmpeg"), std::string::npos) << progress.str();
  EXPECT_FALSE(fs::exists(dir / "preview.mp4"));
  EXPECT_TRUE(fs::exists(dir / "render" / "frame_00002.png"));
}

// LAMINA_UPDATE_GOLDEN=1 must not approve itself: the image goes beside the golden as
// NAME.new.png, the golden is left as it was, and the comparison fails.
TEST(Goldens, UpdateWritesACandidateBesideTheGoldenAndFails) {
  const fs::path golden_dir = test::source_dir() / "tests" / "render" / "golden";
  const std::string name = "update_mode_check";
  Image image(4, 3);
  image.at(1, 1)[0] = 200;
  ASSERT_FALSE(fs::exists(golden_dir / (name + ".png")));
  ::setenv("LAMINA_UPDATE_GOLDEN", "1", 1);
  const std::string message = test::compare_with_golden(image, name);
  ::unsetenv("LAMINA_UPDATE_GOLDEN");
  const fs::path candidate = golden_dir / (name + ".new.png");
  EXPECT_NE(message.find("LAMINA_UPDATE_GOLDEN=1 wrote the candidate"), std::string::npos)
      << message;
  EXPECT_FALSE(fs::exists(golden_dir / (name + ".png"))) << "the golden was written";
  ASSERT_TRUE(fs::exists(candidate));
  const Image back = read_png(candidate);
  EXPECT_EQ(back.rgb, image.rgb);
  fs::remove(candidate);
  // Without the variable, a missing golden is a failure too.
  EXPECT_NE(test::compare_with_golden(image, name), "");
}

}  // namespace
}  // namespace lamina::render
