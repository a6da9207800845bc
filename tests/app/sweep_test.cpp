// `lamina sweep` and `lamina sweep collect` as a user runs them, without GNU parallel (the
// Python tests run a whole sweep with it): the folder, one job run by hand, the table.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/test_support.hpp"

namespace lamina {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
    lines.push_back(text.substr(start, end - start));
  return lines;
}

TEST(Sweep, WritesItsRunsAndCollectsWhatTheyLeft) {
  const fs::path dir = test::fresh_dir("sweep_cli") / "sweep";
  const std::string scene =
      (test::source_dir() / "tests" / "python" / "scenes" / "small_tear.json").string();
  const auto made =
      test::run_command(test::lamina_binary() + " sweep " + scene +
                        " --vary materials.paper.toughness=10,60 --frames 2 -o " + dir.string());
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::vector<std::string> jobs = lines_of(slurp(dir / "jobs.txt"));
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_NE(jobs[1].find(" run scenes/001.json -o runs/001 --continue --threads 1"),
            std::string::npos)
      << jobs[1];
  const auto resolved = nlohmann::json::parse(slurp(dir / "scenes" / "001.json"));
  EXPECT_EQ(resolved["materials"]["paper"]["toughness"], 60);
  EXPECT_EQ(resolved["time"]["frames"], 2);
  EXPECT_NE(slurp(dir / "slurm.sbatch").find("#SBATCH --array=0-1\n"), std::string::npos);

  // Run the second job only; the first is then missing from the table.
  const auto ran = test::run_command("cd " + dir.string() + " && " + jobs[1]);
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  const auto collected =
      test::run_command(test::lamina_binary() + " sweep collect " + dir.string());
  ASSERT_EQ(collected.exit_code, 0) << collected.err;
  const std::vector<std::string> rows = lines_of(slurp(dir / "results.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].rfind("run,materials.paper.toughness,status,frames_done,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[1], "000,10,missing,,,,,,,,,,,");
  const auto summary = nlohmann::json::parse(slurp(dir / "runs" / "001" / "summary.json"));
  EXPECT_EQ(rows[2].rfind("001,60,completed,2,2," + summary["triangles"].dump() + ",", 0), 0u)
      << rows[2];
  EXPECT_TRUE(fs::exists(dir / "plots" / "fragments.png"));
  EXPECT_TRUE(fs::exists(dir / "plots" / "crack_length.svg"));
}

}  // namespace
}  // namespace lamina
