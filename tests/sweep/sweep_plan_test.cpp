// What a sweep runs: --vary and --seeds read, the combinations in order (sweep/sweep_plan.hpp).
#include <gtest/gtest.h>

#include "lamina/core/error.hpp"
#include "lamina/sweep/sweep_plan.hpp"

namespace lamina {
namespace {

TEST(SweepPlan, ValuesSplitAtCommasOutsideBracketsAndQuotes) {
  const SweepAxis axis = parse_vary(R"(sheet.placement.origin=[0,0,1],[0,0.5,2],"a,b",x)");
  EXPECT_EQ(axis.path, "sheet.placement.origin");
  ASSERT_EQ(axis.texts.size(), 4u);
  EXPECT_EQ(axis.texts[0], "[0,0,1]");
  EXPECT_EQ(axis.values[1], nlohmann::json({0, 0.5, 2}));
  EXPECT_EQ(axis.values[2], "a,b");
  EXPECT_EQ(axis.values[3], "x");  // not JSON: a string, as --set takes it
  EXPECT_EQ(parse_vary("materials.paper.toughness=10,2.5e1").values[1], 25.0);
  EXPECT_THROW(parse_vary("toughness"), Error);
  EXPECT_THROW(parse_vary("=1,2"), Error);
  EXPECT_THROW(parse_vary("a.b=1,,2"), Error);
}

TEST(SweepPlan, SeedsAreARangeOfWholeNumbers) {
  const SweepAxis seeds = parse_seeds("3-6");
  EXPECT_EQ(seeds.path, "seed");
  EXPECT_EQ(seeds.texts, (std::vector<std::string>{"3", "4", "5", "6"}));
  EXPECT_EQ(parse_seeds("7").values, std::vector<nlohmann::json>{7});
  for (const char* bad : {"6-3", "a-b", "-1", "1-", "1.5-2", "0-100000"})
    EXPECT_THROW(parse_seeds(bad), Error) << bad;
}

TEST(SweepPlan, CombinationsRunTheFirstAxisSlowest) {
  const std::vector<SweepRun> runs =
      sweep_runs({parse_vary("a=1,2"), parse_vary("b=x,y,z"), parse_seeds("1-2")});
  ASSERT_EQ(runs.size(), 12u);
  EXPECT_EQ(runs[0].name, "000");
  EXPECT_EQ(runs[11].name, "011");
  EXPECT_EQ(runs[7].settings, (std::vector<std::string>{"a=2", "b=x", "seed=2"}));
  EXPECT_EQ(runs[5].settings, (std::vector<std::string>{"a=1", "b=z", "seed=2"}));
  EXPECT_EQ(runs[5].index, 5);
  // Names stay one width however many runs there are.
  EXPECT_EQ(sweep_runs({parse_seeds("0-1000")}).back().name, "1000");
  EXPECT_EQ(sweep_runs({parse_seeds("0-1000")}).front().name, "0000");
  EXPECT_THROW(sweep_runs({parse_vary("a=1,2"), parse_vary("a=3")}), Error);
}

TEST(SweepPlan, ShellWordsAreQuotedOnlyWhenTheyNeedIt) {
  EXPECT_EQ(shell_quote("/usr/bin/lamina"), "/usr/bin/lamina");
  EXPECT_EQ(shell_quote("/opt/my lamina/lamina"), "'/opt/my lamina/lamina'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote(""), "''");
}

}  // namespace
}  // namespace lamina
