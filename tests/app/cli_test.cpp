// The command line as a user runs it: output folder contract, refusals, exit codes.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "lamina/scene/scene_io.hpp"
#include "support/output_contract.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

namespace fs = std::filesystem;

std::string bin() { return test::lamina_binary(); }
std::string scene(const std::string& name) {
  return (test::source_dir() / "scenes" / name).string();
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Cli, RunWritesAFolderThatFollowsTheOutputContract) {
  const fs::path out = test::fresh_dir("cli_run") / "out";
  const auto r = test::run_command(bin() + " run " + scene("default.json") + " -o " + out.string() +
                                   " --frames 3 --progress none --set mesh.max_edge=0.05");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::output_contract_problems(out), std::vector<std::string>{});
  // The manifest lists every frame's files and the resolved scene records the override.
  const auto manifest = nlohmann::json::parse(slurp(out / "manifest.json"));
  EXPECT_EQ(manifest["frames"].size(), 4u);
  const auto resolved = nlohmann::json::parse(slurp(out / "scene.resolved.json"));
  EXPECT_DOUBLE_EQ(resolved["mesh"]["max_edge"].get<double>(), 0.05);
  EXPECT_EQ(resolved["time"]["frames"].get<int>(), 3);
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_EQ(summary["frames_done"], 3);
  // info reads it back.
  const auto info = test::run_command(bin() + " info " + out.string());
  EXPECT_EQ(info.exit_code, 0);
  EXPECT_NE(info.out.find("completed"), std::string::npos) << info.out;
  // and the energy ledger summed over the frames: the books close.
  EXPECT_NE(info.out.find("energy   at frame 3"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("dissipated"), std::string::npos) << info.out;
  const auto at = info.out.find("balance");
  ASSERT_NE(at, std::string::npos) << info.out;
  const auto percent = info.out.find("% of the work", at);
  ASSERT_NE(percent, std::string::npos) << info.out;
  const auto open = info.out.rfind('(', percent);
  EXPECT_LT(std::stod(info.out.substr(open + 1, percent - open - 1)), 0.01) << info.out;
}

TEST(Cli, ExistingOutputIsRefusedAndLeftUntouched) {
  const fs::path out = test::fresh_dir("cli_refuse") / "out";
  const std::string base = bin() + " run " + scene("default.json") + " -o " + out.string() +
                           " --frames 1 --progress none --set mesh.max_edge=0.06";
  ASSERT_EQ(test::run_command(base).exit_code, 0);
  const std::string stats = slurp(out / "stats.jsonl"), manifest = slurp(out / "manifest.json");
  const auto again = test::run_command(base);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(out / "stats.jsonl"), stats);
  EXPECT_EQ(slurp(out / "manifest.json"), manifest);
  // --force replaces it; a folder that is not a run folder is never wiped.
  EXPECT_EQ(test::run_command(base + " --force").exit_code, 0);
  const fs::path other = test::fresh_dir("cli_refuse_other");
  std::ofstream(other / "precious.txt") << "keep me";
  const auto wipe = test::run_command(bin() + " run " + scene("default.json") + " -o " +
                                      other.string() + " --frames 1 --progress none --force");
  EXPECT_EQ(wipe.exit_code, 2);
  EXPECT_EQ(slurp(other / "precious.txt"), "keep me");
}

TEST(Cli, ExitCodesForBadInput) {
  const fs::path dir = test::fresh_dir("cli_bad");
  std::ofstream(dir / "syntax.json") << "{ \"version\": 1, \n  \"name\": }";
  std::ofstream(dir / "type.json")
      << R"({ "version": 1, "materials": { "p": { "density": "heavy" } }, "sheet": { "size": [1, 1] } })";
  struct Case {
    std::string args;
    int code;
    std::string mentions;
  };
  const std::vector<Case> cases = {
      {"run " + (dir / "missing.json").string(), 66, "missing.json"},
      {"run " + (dir / "syntax.json").string() + " -o " + (dir / "o1").string(), 65,
       "syntax.json:2:"},
      {"run " + (dir / "type.json").string() + " -o " + (dir / "o2").string(), 65,
       "/materials/p/density"},
      {"validate " + (dir / "type.json").string(), 65, "/materials/p/density"},
      {"run " + scene("default.json") + " --frames -3", 2, "frames"},
      {"frobnicate", 2, ""},
      {"run " + scene("default.json") + " -o " + (dir / "o3").string() + " --set mesh.nonsense=1",
       2, "mesh.nonsense"},
  };
  for (const Case& c : cases) {
    const auto r = test::run_command(bin() + " " + c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << c.args << "\n" << r.err;
  }
  // Nothing was written for the refused runs.
  EXPECT_FALSE(fs::exists(dir / "o1"));
  EXPECT_FALSE(fs::exists(dir / "o2"));
  EXPECT_FALSE(fs::exists(dir / "o3"));
}

TEST(Cli, ValidatePrintsTheResolvedSceneAndSchemaListsSections) {
  const auto v = test::run_command(bin() + " validate " + scene("default.json"));
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const auto j = nlohmann::json::parse(v.out);
  EXPECT_EQ(j["name"], "default");
  EXPECT_TRUE(j["materials"]["paper"].contains("rayleigh_beta"));
  // The resolved scene is what the library resolves, down to the defaults it filled in.
  EXPECT_EQ(j, scene_to_json(load_scene(scene("default.json"))));
  EXPECT_EQ(j["time"]["fps"], Scene{}.time.fps);
  const auto s = test::run_command(bin() + " schema");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto schema = nlohmann::json::parse(s.out);
  // The library's reference, whole: the scene's sections in the field table's order, each
  // described as an object, a list or a map of them, and a default checked.
  EXPECT_EQ(schema, scene_schema());
  std::vector<std::string> keys;
  for (const auto& f : schema.at("fields")) keys.push_back(f.at("key").get<std::string>());
  EXPECT_EQ(keys,
            (std::vector<std::string>{"version", "name", "seed", "time", "gravity", "materials",
                                      "sheet", "mesh", "fracture", "solver", "contact", "handles",
                                      "obstacles", "camera", "output"}));
  for (const auto& f : schema.at("fields")) {
    const std::string key = f.at("key");
    const std::string type = f.at("type");
    if (key == "time" || key == "sheet" || key == "mesh" || key == "fracture" || key == "solver" ||
        key == "camera" || key == "output")
      EXPECT_EQ(type, "object") << key;
    if (key == "handles" || key == "obstacles") EXPECT_EQ(type, "array") << key;
    if (key == "materials") EXPECT_EQ(type, "map") << key;
    if (key == "mesh") {
      bool found = false;
      for (const auto& m : f.at("fields"))
        if (m.at("key") == "max_edge") {
          EXPECT_EQ(m.at("default").get<double>(), Scene{}.mesh.max_edge);
          found = true;
        }
      EXPECT_TRUE(found) << "mesh.max_edge";
    }
  }
  // --markdown prints the page docs/scene.md is.
  const auto md = test::run_command(bin() + " schema --markdown");
  ASSERT_EQ(md.exit_code, 0) << md.err;
  EXPECT_EQ(md.out, slurp(test::source_dir() / "docs" / "scene.md"));
}

TEST(Cli, SameSceneGivesSameBytesWithOneAndTwoThreads) {
  // The richest scene there is: two layers joined by springs, a notch, a handle on one
  // layer only, a dynamic ball, a moving box, every output format. It tears in both layers
  // every frame, capped at 20 cuts a frame (uncapped it shatters, 200 cuts a frame, and
  // the three runs took 5 minutes).
  const fs::path dir = test::fresh_dir("cli_determinism");
  const std::string base = bin() + " run " +
                           (test::source_dir() / "tests" / "scenes" / "rich.json").string() +
                           " --progress none";
  ASSERT_EQ(test::run_command(base + " --threads 1 -o " + (dir / "a").string()).exit_code, 0);
  ASSERT_EQ(test::run_command(base + " --threads 2 -o " + (dir / "b").string()).exit_code, 0);
  ASSERT_EQ(test::run_command(base + " --threads 2 -o " + (dir / "c").string()).exit_code, 0);
  int compared = 0;
  for (const char* sub : {"frames", "obj", "vtu", "checkpoints", "material"}) {
    for (const auto& e : fs::directory_iterator(dir / "a" / sub)) {
      const fs::path rel = fs::path(sub) / e.path().filename();
      const std::string a = slurp(e.path());
      EXPECT_EQ(a, slurp(dir / "b" / rel)) << rel;
      EXPECT_EQ(a, slurp(dir / "c" / rel)) << rel;
      ++compared;
    }
  }
  // 13 frames × 2 layers of PLY, OBJ and VTU, 2 MTL files, 3 checkpoints, and a material
  // mesh at frame 0 and after every frame that cut (the sheet tears: one per frame).
  int cut_frames = 0;
  {
    std::ifstream in(dir / "a" / "stats.jsonl");
    std::string row;
    while (std::getline(in, row))
      cut_frames += nlohmann::json::parse(row)["new_cuts"].get<int>() > 0;
  }
  EXPECT_GT(cut_frames, 0) << "the rich scene must tear";
  EXPECT_EQ(compared, 13 * 2 * 3 + 2 + 3 + 1 + cut_frames);
  EXPECT_EQ(slurp(dir / "a" / "lamina.pvd"), slurp(dir / "b" / "lamina.pvd"));
  EXPECT_EQ(slurp(dir / "a" / "scene.resolved.json"), slurp(dir / "b" / "scene.resolved.json"));
  // The run really exercised its parts: the ball hit the sheet and springs held the layers.
  const auto summary = nlohmann::json::parse(slurp(dir / "a" / "summary.json"));
  EXPECT_GT(summary["springs_alive"].get<int>(), 0);
  std::ifstream stats(dir / "a" / "stats.jsonl");
  std::string line;
  int contacts = 0;
  while (std::getline(stats, line)) contacts += nlohmann::json::parse(line)["contacts"].get<int>();
  EXPECT_GT(contacts, 0);
}

TEST(Cli, QuietAndVerbose) {
  const fs::path dir = test::fresh_dir("cli_verbosity");
  const std::string base =
      bin() + " run " + scene("default.json") + " --frames 1 --set mesh.max_edge=0.06";
  const auto q = test::run_command(base + " -q -o " + (dir / "q").string());
  EXPECT_EQ(q.exit_code, 0);
  EXPECT_EQ(q.err, "");
  const auto v = test::run_command(base + " -v --progress none -o " + (dir / "v").string());
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.err.find("triangles"), std::string::npos) << v.err;

  // render: stderr is a pipe here, so progress comes as plain lines (no carriage returns),
  // and -q silences it.
  const std::string render = bin() + " render " + (dir / "q").string() + " --width 64 --height 48";
  const auto r = test::run_command(render);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("render: frames 2/2\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  const auto rq = test::run_command(render + " -q");
  EXPECT_EQ(rq.exit_code, 0);
  EXPECT_EQ(rq.err, "");
}

}  // namespace
}  // namespace lamina
