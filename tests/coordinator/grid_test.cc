// Grid files: the shipped grids expand to the paper's points, and malformed
// files fail naming the line and the field.
#include "coordinator/grid.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <set>
#include <tuple>

namespace spingrasp::coordinator {
namespace {

std::string Grids(const std::string& name) {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  return std::string(root != nullptr ? root : ".") + "/grids/" + name;
}

std::set<std::pair<double, double>> Cartesian(const Grid& grid) {
  std::set<std::pair<double, double>> out;
  for (const auto& c : grid.cartesian) out.emplace(c[0], c[1]);
  return out;
}

void ExpectDistinctKeysAndIds(const std::vector<storage::GridPoint>& points) {
  std::set<std::tuple<double, double, double, double>> keys;
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(points[i].task_id, static_cast<std::int64_t>(i));
    keys.emplace(points[i].phi1_deg, points[i].phi2_deg, points[i].phi3_deg, points[i].spin_deg_s);
  }
  EXPECT_EQ(keys.size(), points.size());
}

const std::vector<double> kPhi3 = {0, 45, 90, 135, 180, 225, 270, 315};

TEST(GridTest, PaperDemoIsTheFourAdjacentCartesianPointsTimesPhi3TimesSpin) {
  const Grid grid = LoadGrid(Grids("paper-demo"));
  EXPECT_EQ(grid.name, "paper-demo");
  EXPECT_EQ(Cartesian(grid), (std::set<std::pair<double, double>>{{30, 0}, {60, 0}, {30, 45}, {60, 45}}));
  EXPECT_EQ(grid.phi3_deg, kPhi3);
  EXPECT_EQ(grid.spin_deg_s, (std::vector<double>{-4, 4}));
  const auto points = grid.Points();
  EXPECT_EQ(points.size(), 64u);
  ExpectDistinctKeysAndIds(points);
}

TEST(GridTest, Full560IsThirtyFiveCartesianPointsTimesPhi3TimesSpin) {
  const Grid grid = LoadGrid(Grids("full-560"));
  std::set<std::pair<double, double>> expected;
  for (int phi1 = -90; phi1 <= 90; phi1 += 30) {
    for (int phi2 = -90; phi2 <= 90; phi2 += 45) expected.emplace(phi1, phi2);
  }
  EXPECT_EQ(expected.size(), 35u);
  EXPECT_EQ(Cartesian(grid), expected);
  EXPECT_EQ(grid.phi3_deg, kPhi3);
  const auto points = grid.Points();
  EXPECT_EQ(points.size(), 560u);
  ExpectDistinctKeysAndIds(points);
}

// The online protocol draws phi1 in [30, 60], phi2 and phi3 in [0, 45], spin in [-4, 4]: the dense grid
// spans exactly that box, so that no draw is more than half a step from a grid point.
TEST(GridTest, ProtocolDenseSpansTheProtocolsDrawRegionAtItsSteps) {
  const Grid grid = LoadGrid(Grids("protocol-dense"));
  std::set<std::pair<double, double>> expected;
  for (int phi1 = 30; phi1 <= 60; phi1 += 10)
    for (int phi2 = 0; phi2 <= 45; phi2 += 15) expected.emplace(phi1, phi2);
  EXPECT_EQ(Cartesian(grid), expected);
  EXPECT_EQ(grid.phi3_deg, (std::vector<double>{0, 15, 30, 45}));
  EXPECT_EQ(grid.spin_deg_s, (std::vector<double>{-4, -2, 0, 2, 4}));
  const auto points = grid.Points();
  EXPECT_EQ(points.size(), 320u);
  ExpectDistinctKeysAndIds(points);
}

TEST(GridTest, TinyHasTwoToFourPointsInsideThePaperDemo) {
  const Grid tiny = LoadGrid(Grids("tiny"));
  const auto points = tiny.Points();
  EXPECT_GE(points.size(), 2u);
  EXPECT_LE(points.size(), 4u);
  std::set<std::tuple<double, double, double, double>> demo;
  for (const auto& p : LoadGrid(Grids("paper-demo")).Points()) demo.emplace(p.phi1_deg, p.phi2_deg, p.phi3_deg, p.spin_deg_s);
  for (const auto& p : points) EXPECT_EQ(demo.count({p.phi1_deg, p.phi2_deg, p.phi3_deg, p.spin_deg_s}), 1u);
}

TEST(GridTest, ARangeAndItsListGiveTheSameSpec) {
  const Grid range = ParseGrid(
      "format: spingrasp-grid 1\ncartesian: {phi1_deg: {from: 30, to: 60, step: 30}, phi2_deg: [0]}\n"
      "phi3_deg: {from: 0, to: 90, step: 45}\nspin_deg_s: [4]\n",
      "range", "a");
  const Grid list = ParseGrid(
      "format: spingrasp-grid 1\nname: b\ncartesian:\n  points: [[30, 0], [60, 0]]\nphi3_deg: [0, 45, 90]\nspin_deg_s: [4]\n",
      "list", "unused");
  EXPECT_EQ(range.Spec(), list.Spec());
  EXPECT_EQ(range.name, "a");
  EXPECT_EQ(list.name, "b");
}

TEST(GridTest, ErrorsNameTheFileTheLineAndTheField) {
  try {
    ParseGrid("format: spingrasp-grid 1\ncartesian: {points: [[30, 0]]}\nphi3_deg: [0]\nspin_deg_s: [4, -91]\n", "g.yaml", "g");
    FAIL() << "no error";
  } catch (const GridError& e) {
    EXPECT_EQ(e.file(), "g.yaml");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.field(), "spin_deg_s[1]");
    EXPECT_STREQ(e.what(), "g.yaml:4: spin_deg_s[1]: must be in [-90, 90], got -91");
  }
  EXPECT_THROW(ParseGrid("format: spingrasp-grid 1\ncartesian: {}\nphi3_deg: [0]\nspin_deg_s: [4]\n", "g", "g"), GridError);
  EXPECT_THROW(ParseGrid("- 1\n- 2\n", "g", "g"), GridError);
  EXPECT_THROW(LoadGrid(Grids("no-such-grid")), GridError);
}

// Points one by one: task ids in list order, the spec lists them, and the same checks as a product.
TEST(GridTest, KeysGiveThePointsInListOrder) {
  const Grid grid = ParseGrid("format: spingrasp-grid 1\nname: failed\nkeys: [[34.5, 6, 20.25, -3.5], [51, 12.5, 40, 1.75]]\n",
                              "k.yaml", "k");
  EXPECT_EQ(grid.name, "failed");
  ASSERT_EQ(grid.size(), 2u);
  const std::vector<storage::GridPoint> points = grid.Points();
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].task_id, 0);
  EXPECT_EQ(points[0].phi1_deg, 34.5);
  EXPECT_EQ(points[0].phi3_deg, 20.25);
  EXPECT_EQ(points[1].task_id, 1);
  EXPECT_EQ(points[1].spin_deg_s, 1.75);
  EXPECT_EQ(grid.Spec()["keys"], nlohmann::json::parse("[[34.5, 6, 20.25, -3.5], [51, 12.5, 40, 1.75]]"));
  const auto error_of = [](const std::string& text) {
    try {
      ParseGrid(text, "k.yaml", "k");
    } catch (const GridError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("format: spingrasp-grid 1\nkeys: [[30, 0, 0]]\n").find("keys[0]"), std::string::npos);
  EXPECT_NE(error_of("format: spingrasp-grid 1\nkeys: [[30, 0, 0, 95]]\n").find("keys[0][3]: must be in [-90, 90]"),
            std::string::npos);
  EXPECT_NE(error_of("format: spingrasp-grid 1\nkeys: [[30, 0, 0, 4], [30, 0, 0, 4]]\n").find("appears twice"),
            std::string::npos);
  EXPECT_NE(error_of("format: spingrasp-grid 1\nkeys: [[30, 0, 0, 4], [30, 0, -360, 4]]\n")
                .find("(30, 0, -360, 4) is the orientation of (30, 0, 0, 4)"),
            std::string::npos);
  EXPECT_NE(error_of("format: spingrasp-grid 1\nkeys: [[30, 0, 0, 4]]\nphi3_deg: [0]\n").find("not both"),
            std::string::npos);
  EXPECT_NE(error_of("format: spingrasp-grid 1\nkeys: []\n").find("non-empty"), std::string::npos);
}

// A product too large for memory is refused before it is made: 36,001 x 36,001 Cartesian points.
TEST(GridTest, AnOversizedProductIsRefusedBeforeItIsBuilt) {
  try {
    ParseGrid("format: spingrasp-grid 1\ncartesian:\n  phi1_deg: {from: -180, to: 180, step: 0.01}\n"
              "  phi2_deg: {from: -180, to: 180, step: 0.01}\nphi3_deg: [0]\nspin_deg_s: [4]\n",
              "big.yaml", "big");
    FAIL() << "no error";
  } catch (const GridError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 100000 Cartesian points"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spingrasp::coordinator
