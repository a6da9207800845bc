// Runs that survive being killed: checkpoints, resume, interruption, refusal, failure.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/output_contract.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

const std::string kScene = (test::source_dir() / "scenes" / "default.json").string();
const std::string kArgs =
    " --frames 60 --progress none --checkpoint-every 5 --set mesh.max_edge=0.05";

std::string run_cmd(const fs::path& out) {
  return test::lamina_binary() + " run " + kScene + " -o " + out.string() + kArgs;
}

/// Starts a run in the background and sends `signal` once checkpoint `frame` exists.
test::CommandResult run_and_signal(const fs::path& out, int frame, const char* signal) {
  char ckpt[16];
  std::snprintf(ckpt, sizeof ckpt, "%05d.ckpt", frame);
  const std::string script = "( " + run_cmd(out) + " & pid=$!; while [ ! -f " +
                             (out / "checkpoints" / ckpt).string() +
                             " ] && kill -0 $pid 2>/dev/null; do sleep 0.01; done; kill -" +
                             signal + " $pid; wait $pid; echo exit=$? )";
  return test::run_command("bash -c '" + script + "'");
}

void expect_same_frames(const fs::path& a, const fs::path& b) {
  int compared = 0;
  for (const auto& e : fs::directory_iterator(a / "frames")) {
    EXPECT_EQ(slurp(e.path()), slurp(b / "frames" / e.path().filename())) << e.path().filename();
    ++compared;
  }
  EXPECT_EQ(compared, 61);  // frames 0 to 60
}

std::vector<int> stats_frames(const fs::path& out) {
  std::vector<int> frames;
  std::ifstream in(out / "stats.jsonl");
  std::string line;
  while (std::getline(in, line)) frames.push_back(nlohmann::json::parse(line)["frame"].get<int>());
  return frames;
}

// ctest runs each test in its own process, possibly at the same time as the others, so each
// test makes its own uninterrupted reference run.
class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    reference_ = test::fresh_dir("resume_reference_" + name) / "out";
    ASSERT_EQ(test::run_command(run_cmd(reference_)).exit_code, 0);
  }
  fs::path reference_;
};

TEST_F(Resume, KilledRunResumesBitIdentical) {
  const fs::path out = test::fresh_dir("resume_kill") / "out";
  // Killed at frame 45, after the sheet has begun to tear (frame 43 at this resolution), so
  // the resume replays cuts from the checkpoint's topology log.
  int cuts_before_kill = 0;
  {
    std::ifstream in(reference_ / "stats.jsonl");
    std::string line;
    while (std::getline(in, line)) {
      const auto j = nlohmann::json::parse(line);
      if (j["frame"].get<int>() <= 45) cuts_before_kill += j["new_cuts"].get<int>();
    }
  }
  ASSERT_GT(cuts_before_kill, 0) << "the run must be tearing when it is killed";
  run_and_signal(out, 45, "9");
  ASSERT_TRUE(fs::exists(out / "checkpoints" / "00045.ckpt"));
  ASSERT_FALSE(fs::exists(out / "frames" / "layer0_00060.ply"))
      << "the run finished before it was killed";
  const auto r =
      test::run_command(test::lamina_binary() + " resume " + out.string() + " --progress none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_frames(reference_, out);
  std::vector<int> expected(60);
  for (int i = 0; i < 60; ++i) expected[i] = i + 1;
  EXPECT_EQ(stats_frames(out), expected);  // every frame once, in order
  EXPECT_EQ(test::output_contract_problems(out), std::vector<std::string>{});
}

TEST_F(Resume, CorruptNewestCheckpointIsSkipped) {
  const fs::path out = test::fresh_dir("resume_corrupt") / "out";
  run_and_signal(out, 20, "9");
  // Flip a byte in the middle of the newest checkpoint, and leave a torn temp file beside it.
  std::vector<fs::path> ckpts;
  for (const auto& e : fs::directory_iterator(out / "checkpoints")) ckpts.push_back(e.path());
  std::sort(ckpts.begin(), ckpts.end());
  std::string bytes = slurp(ckpts.back());
  bytes[bytes.size() / 2] ^= 0x5a;
  std::ofstream(ckpts.back(), std::ios::binary) << bytes;
  std::ofstream(out / "checkpoints" / "00025.ckpt.tmp") << "torn";
  const auto r =
      test::run_command(test::lamina_binary() + " resume " + out.string() + " --progress none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(out / "log.txt").find("skipped checkpoint " + ckpts.back().filename().string()),
            std::string::npos);
  expect_same_frames(reference_, out);
}

TEST_F(Resume, InterruptFinishesTheFrameAndCheckpoints) {
  const fs::path out = test::fresh_dir("resume_int") / "out";
  const auto r = run_and_signal(out, 5, "INT");
  EXPECT_NE(r.out.find("exit=130"), std::string::npos) << r.out << r.err;
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  const int done = summary["frames_done"].get<int>();
  char ckpt[16];
  std::snprintf(ckpt, sizeof ckpt, "%05d.ckpt", done);
  EXPECT_TRUE(fs::exists(out / "checkpoints" / ckpt))
      << "no checkpoint of the interrupted frame " << done;
  ASSERT_EQ(
      test::run_command(test::lamina_binary() + " resume " + out.string() + " --progress none")
          .exit_code,
      0);
  expect_same_frames(reference_, out);
}

TEST_F(Resume, ResumingToMoreFramesAndRefusingAChangedScene) {
  const fs::path out = test::fresh_dir("resume_more") / "out";
  fs::copy(reference_, out, fs::copy_options::recursive);
  const auto longer = test::run_command(test::lamina_binary() + " resume " + out.string() +
                                        " --frames 65 --progress none");
  ASSERT_EQ(longer.exit_code, 0) << longer.err;
  EXPECT_EQ(stats_frames(out).size(), 65u);
  EXPECT_TRUE(fs::exists(out / "frames" / "layer0_00065.ply"));
  // Editing the resolved scene changes its hash: resuming is refused and nothing changes.
  auto scene = nlohmann::json::parse(slurp(out / "scene.resolved.json"));
  scene["gravity"] = {0, 0, -1};
  std::ofstream(out / "scene.resolved.json") << scene.dump(2);
  const std::string stats = slurp(out / "stats.jsonl");
  const auto changed =
      test::run_command(test::lamina_binary() + " resume " + out.string() + " --frames 70");
  EXPECT_EQ(changed.exit_code, 65);
  EXPECT_NE(changed.err.find("scene changed"), std::string::npos) << changed.err;
  EXPECT_EQ(slurp(out / "stats.jsonl"), stats);
}

TEST(Failure, BlowUpExitsOneWithTheReasonAndKeepsTheCheckpoint) {
  // The paper's explicit bending with a huge step and stiff bending is unstable. Self-contact
  // is off: the exploding sheet would only give it ever more pairs to sort until it fails.
  const fs::path out = test::fresh_dir("blowup") / "out";
  const auto r = test::run_command(
      test::lamina_binary() + " run " + kScene + " -o " + out.string() +
      " --progress none --frames 60 --checkpoint-every 1 --set time.fps=2 --set time.substeps=1"
      " --set solver.bending=explicit --set materials.paper.bending_stiffness=1"
      " --set solver.strain_limit=[0.001,1000] --set solver.bend_limit_deg=180"
      " --set fracture.enabled=false --set contact.self=false");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("frame"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["status"], "failed");
  EXPECT_NE(summary["reason"].get<std::string>().find("stage"), std::string::npos)
      << summary["reason"];
  EXPECT_TRUE(fs::exists(out / "checkpoints" / "00001.ckpt"));
}

}  // namespace
}  // namespace lamina
