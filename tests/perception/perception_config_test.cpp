// The perception family narrowed to a cell's stock.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "brickkit/errors.hpp"
#include "brickkit/perception.hpp"

namespace brickkit {
namespace {

std::vector<std::string> Names(const PerceptionConfig& c) {
  std::vector<std::string> names;
  for (const FamilyMember& m : c.family) names.push_back(m.name);
  return names;
}

TEST(KeepStockedFamily, KeepsTheStockedMembersInTheFamilysOrder) {
  PerceptionConfig c = DefaultPerceptionConfig();
  const double length_2x4 = c.family[4].length;
  KeepStockedFamily({"2x4", "1x2", "2x2"}, "stock", &c);
  EXPECT_EQ(Names(c), (std::vector<std::string>{"1x2", "2x2", "2x4"}));
  EXPECT_DOUBLE_EQ(c.family[2].length, length_2x4);
}

TEST(KeepStockedFamily, AnEmptyStockLeavesTheFamilyWhole) {
  PerceptionConfig c = DefaultPerceptionConfig();
  const std::vector<std::string> before = Names(c);
  KeepStockedFamily({}, "stock", &c);
  EXPECT_EQ(Names(c), before);
  EXPECT_EQ(before.size(), 6u);
}

TEST(KeepStockedFamily, AStockedSizeTheFamilyLacksIsAnInputErrorNamingIt) {
  PerceptionConfig c = DefaultPerceptionConfig();
  c.family.resize(2);  // 1x2, 2x2
  try {
    KeepStockedFamily({"2x2", "2x6"}, "cell.yaml: behaviour.stock", &c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cell.yaml: behaviour.stock"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("2x6"), std::string::npos) << e.what();
  }
  EXPECT_EQ(c.family.size(), 2u) << "the family is left as it was";
}

}  // namespace
}  // namespace brickkit
