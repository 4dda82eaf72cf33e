// Orders and the cell configuration: validated whole, with errors that name the bad value.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>

#include "brickkit/cell_config.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/order.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

const std::vector<std::string> kColours = {"red", "blue"};

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Order, CountsAreWholeNonNegativeNumbers) {
  EXPECT_EQ(ParseCount("--red", "3"), 3);
  EXPECT_NE(ErrorOf([] { ParseCount("--red", "-1"); }).find("--red"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseCount("--blue", "two"); }).find("'two' is not a whole number"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseCount("--blue", "2.5"); }), "");
  Order o;
  AddWant("green=2", &o);
  EXPECT_EQ(o["green"], 2);
  EXPECT_NE(ErrorOf([&] { AddWant("green", &o); }).find("COLOUR=N"), std::string::npos);
}

TEST(Order, ValidationNamesTheProblem) {
  EXPECT_EQ(ErrorOf([] { ValidateOrder({{"red", 2}, {"blue", 1}}, kColours, 24, "flags"); }), "");
  EXPECT_NE(ErrorOf([] {
              ValidateOrder({{"teal", 2}}, kColours, 24, "flags");
            }).find("unknown colour 'teal'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ValidateOrder({{"red", 20}, {"blue", 10}}, kColours, 24, "o.yaml");
            }).find("capacity of 24"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ValidateOrder({}, kColours, 24, "flags"); }).find("empty"),
            std::string::npos);
}

TEST(Order, FilesInJsonAndYaml) {
  const auto dir = testing::TempDir("orders");
  std::ofstream(dir / "a.json") << R"({"red": 2, "blue": 3})";
  std::ofstream(dir / "b.yaml") << "order:\n  red: 1\n  blue: 0\n";
  std::ofstream(dir / "c.yaml") << "red: 1\nblue: -2\n";
  std::ofstream(dir / "d.json") << R"({"red": 2, )";
  EXPECT_EQ(LoadOrderFile((dir / "a.json").string()), (Order{{"red", 2}, {"blue", 3}}));
  EXPECT_EQ(LoadOrderFile((dir / "b.yaml").string()), (Order{{"red", 1}, {"blue", 0}}));
  EXPECT_NE(ErrorOf([&] { LoadOrderFile((dir / "c.yaml").string()); }).find("c.yaml:2"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadOrderFile((dir / "d.json").string()); }).find("d.json:1"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadOrderFile((dir / "none.json").string()); }).find("not found"),
            std::string::npos);
}

TEST(Order, PromptAsksForEachColour) {
  std::istringstream in("2\n\n");
  std::ostringstream out;
  const Order o = PromptOrder(in, out, kColours);
  EXPECT_EQ(o, (Order{{"red", 2}, {"blue", 0}}));
  EXPECT_NE(out.str().find("How many blue bricks?"), std::string::npos);
}

TEST(CellConfig, SafetyLimitsAreRequiredAndBounded) {
  const CellConfig c = LoadCellConfig(testing::SourcePath("config/cell.yaml"));
  EXPECT_DOUBLE_EQ(c.grasp_force, 20);
  EXPECT_DOUBLE_EQ(c.cobot_tcp_speed, 0.25);
  const auto dir = testing::TempDir("cell");
  std::ofstream(dir / "no_force.yaml")
      << "safety:\n  max_tcp_speed: 1.7\n  cobot_tcp_speed: 0.25\n  clearance_z: 0.2\n"
         "  hazard_height: 0.07\n  hazard_min_area: 0.0025\n";
  EXPECT_NE(ErrorOf([&] {
              LoadCellConfig((dir / "no_force.yaml").string());
            }).find("missing required field 'grasp_force_n'"),
            std::string::npos);
  std::ofstream(dir / "fast.yaml")
      << "safety:\n  grasp_force_n: 20\n  max_tcp_speed: 1.7\n  cobot_tcp_speed: 0.5\n"
         "  clearance_z: 0.2\n  hazard_height: 0.07\n  hazard_min_area: 0.0025\n";
  EXPECT_NE(ErrorOf([&] { LoadCellConfig((dir / "fast.yaml").string()); }).find("fast.yaml:4"),
            std::string::npos);
}

TEST(CellConfig, StockNamesFamilySizesOrSaysWhichIsUnknown) {
  const auto dir = testing::TempDir("cell_stock");
  const std::string safety =
      "safety:\n  grasp_force_n: 20\n  max_tcp_speed: 1.7\n  cobot_tcp_speed: 0.25\n"
      "  clearance_z: 0.2\n  hazard_height: 0.07\n  hazard_min_area: 0.0025\n";
  std::ofstream(dir / "stock.yaml") << safety << "behaviour:\n  stock: [2x4, 2x2, 2x4]\n";
  EXPECT_EQ(LoadCellConfig((dir / "stock.yaml").string()).stock,
            (std::vector<std::string>{"2x4", "2x2"}));
  EXPECT_TRUE(LoadCellConfig(testing::SourcePath("config/cell.yaml")).stock.empty());
  std::ofstream(dir / "bad_stock.yaml") << safety << "behaviour:\n  stock: [2x4, 3x3]\n";
  const std::string error = ErrorOf([&] { LoadCellConfig((dir / "bad_stock.yaml").string()); });
  EXPECT_NE(error.find("bad_stock.yaml:9"), std::string::npos) << error;
  EXPECT_NE(error.find("3x3"), std::string::npos) << error;
}

TEST(CellConfig, ReconnectingIsOffUnlessTheFileSaysHowOften) {
  EXPECT_EQ(LoadCellConfig(testing::SourcePath("config/cell.yaml")).reconnect_attempts, 2);
  const auto dir = testing::TempDir("cell_reconnect");
  const std::string safety =
      "safety:\n  grasp_force_n: 20\n  max_tcp_speed: 1.7\n  cobot_tcp_speed: 0.25\n"
      "  clearance_z: 0.2\n  hazard_height: 0.07\n  hazard_min_area: 0.0025\n";
  std::ofstream(dir / "none.yaml") << safety;
  EXPECT_EQ(LoadCellConfig((dir / "none.yaml").string()).reconnect_attempts, 0);
  std::ofstream(dir / "three.yaml") << safety << "behaviour:\n  reconnect_attempts: 3\n";
  EXPECT_EQ(LoadCellConfig((dir / "three.yaml").string()).reconnect_attempts, 3);
  for (const char* bad : {"1.5", "11", "-1"}) {
    std::ofstream(dir / "bad.yaml")
        << safety << "behaviour:\n  reconnect_attempts: " << bad << "\n";
    const std::string error = ErrorOf([&] { LoadCellConfig((dir / "bad.yaml").string()); });
    EXPECT_NE(error.find("bad.yaml:9"), std::string::npos) << bad << ": " << error;
    EXPECT_NE(error.find("reconnect_attempts"), std::string::npos) << bad << ": " << error;
  }
}

}  // namespace
}  // namespace brickkit
