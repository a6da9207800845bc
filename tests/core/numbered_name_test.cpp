// match_numbered: the output folder's file names, their numbers, and the names that are not.
#include <gtest/gtest.h>

#include <optional>
#include <stdexcept>
#include <vector>

#include "lamina/core/numbered_name.hpp"

namespace lamina {
namespace {

using Numbers = std::optional<std::vector<int>>;
Numbers numbers(std::vector<int> v) { return v; }

TEST(NumberedName, ReadsTheNumbersOfTheOutputFolderNames) {
  EXPECT_EQ(match_numbered("layer1_00042.ply", "layer{}_{5}.ply"), numbers({1, 42}));
  EXPECT_EQ(match_numbered("layer12_01000.ply", "layer{1,6}_{5}.ply"), numbers({12, 1000}));
  EXPECT_EQ(match_numbered("00000.ply", "{5}.ply"), numbers({0}));
  EXPECT_EQ(match_numbered("99999.ckpt", "{5}.ckpt"), numbers({99999}));
  EXPECT_EQ(match_numbered("vtu/layer0_00007.vtu", "vtu/layer{}_{}.vtu"), numbers({0, 7}));
  // A pattern without groups matches its own text and gives no numbers.
  EXPECT_EQ(match_numbered("stats.jsonl", "stats.jsonl"), numbers({}));
  // The largest run a group takes: nine digits.
  EXPECT_EQ(match_numbered("123456789.ply", "{}.ply"), numbers({123456789}));
}

TEST(NumberedName, RefusesWhatIsNotWhollyThePattern) {
  // Too few or too many digits for the group.
  EXPECT_EQ(match_numbered("0042.ply", "{5}.ply"), std::nullopt);
  EXPECT_EQ(match_numbered("000042.ply", "{5}.ply"), std::nullopt);
  EXPECT_EQ(match_numbered("layer1234567_00001.ply", "layer{1,6}_{5}.ply"), std::nullopt);
  // Ten digits would not fit an int for every value, so no group takes them.
  EXPECT_EQ(match_numbered("1234567890.ply", "{}.ply"), std::nullopt);
  // No digits where a group stands, a different literal, text before or after.
  EXPECT_EQ(match_numbered("layer_00001.ply", "layer{}_{5}.ply"), std::nullopt);
  EXPECT_EQ(match_numbered("layer1_00001.obj", "layer{}_{5}.ply"), std::nullopt);
  EXPECT_EQ(match_numbered("xlayer1_00001.ply", "layer{}_{5}.ply"), std::nullopt);
  EXPECT_EQ(match_numbered("layer1_00001.ply.tmp", "layer{}_{5}.ply"), std::nullopt);
  EXPECT_EQ(match_numbered("layer1_00001.pl", "layer{}_{5}.ply"), std::nullopt);
  EXPECT_EQ(match_numbered("", "{5}.ply"), std::nullopt);
  // A sign is not a digit.
  EXPECT_EQ(match_numbered("-0001.ply", "{5}.ply"), std::nullopt);
}

TEST(NumberedName, AMalformedPatternThrows) {
  EXPECT_THROW(match_numbered("1.ply", "{.ply"), std::invalid_argument);
  EXPECT_THROW(match_numbered("1.ply", "{0}.ply"), std::invalid_argument);
  EXPECT_THROW(match_numbered("1.ply", "{3,2}.ply"), std::invalid_argument);
  EXPECT_THROW(match_numbered("1.ply", "{1,10}.ply"), std::invalid_argument);
  EXPECT_THROW(match_numbered("1.ply", "{a}.ply"), std::invalid_argument);
  EXPECT_THROW(match_numbered("1.ply", "{1,}.ply"), std::invalid_argument);
}

}  // namespace
}  // namespace lamina
