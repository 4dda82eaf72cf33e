// The kitting controller end to end in the MuJoCo cell: the course project's demonstrations
// end with the bin holding exactly the order by the simulator's truth, a shortfall ends within
// the wait time, and faults are detected.
#include <gtest/gtest.h>

#include <cstdio>
#include <optional>
#include <sstream>

#include "brickkit/errors.hpp"
#include "brickkit/faults.hpp"
#include "brickkit/kit_controller.hpp"
#include "brickkit/limit_checker.hpp"
#include "brickkit/sim_backend.hpp"
#include "brickkit/trial.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

using testing::SourcePath;

struct KitRun {
  Report report;
  Order bin_truth;
  bool fault_injected = false;
};

KitRun Kit(const std::string& scene, uint64_t seed, const Order& order,
           const std::string& fault = "", bool cobot = false, int reconnect_attempts = 2,
           int fault_frames = 0, double wait_s = 3) {
  const SceneSpec spec = LoadSceneSpec(SourcePath("scenes/" + scene + ".yaml"));
  CellConfig cell = LoadCellConfig(SourcePath("config/cell.yaml"));
  ApplyLayout(spec, &cell);
  cell.wait_s = wait_s;
  cell.reconnect_attempts = reconnect_attempts;
  const Chain chain = Chain::FromUrdfFile(SourcePath("models/panda/panda.urdf"));
  SceneSpec world = spec;
  std::optional<FaultSpec> f;
  if (!fault.empty()) {
    f = ParseFault(fault);
    if (fault_frames > 0) f->count = fault_frames;
    FaultInjector::PrepareScene(*f, {"red"}, seed, &world);
  }
  SimCell sim(GenerateWorld(world, seed), chain);
  Backend b{&sim.arm(), &sim.gripper(), &sim.camera(), nullptr, {}};
  std::unique_ptr<FaultInjector> injector;
  if (f) {
    injector = std::make_unique<FaultInjector>(sim, *f);
    b = {&injector->arm(), &injector->gripper(), &injector->camera(), nullptr, {}};
  }
  KitController controller(b, chain, cell, Perception(), [&](double s) { sim.Wait(s); });
  KitRunOptions options;
  options.cobot = cobot;
  KitRun r;
  r.report = controller.Run(order, options);
  r.bin_truth = sim.truth().BinContents();
  r.fault_injected = injector && injector->record().injected;
  return r;
}

// A right kit: the bin holds exactly the order, and the report says so.
void ExpectRightKit(const KitRun& r, const Order& order) {
  EXPECT_EQ(r.bin_truth, order);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
  EXPECT_EQ(r.report.delivered, order);
}

// Whether the report's warnings say `text` somewhere.
bool Warned(const Report& report, const std::string& text) {
  for (const std::string& w : report.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

TEST(Kitting, Demo1SimpleFulfilsTheOrder) {
  const Order order = {{"red", 2}, {"blue", 2}};
  const KitRun r = Kit("demo1_simple", 21, order);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
  EXPECT_EQ(r.bin_truth, order);
  EXPECT_EQ(r.report.delivered, order);
  EXPECT_EQ(r.report.limit_violations, 0);
  EXPECT_GE(r.report.picks.size(), 4u);
  EXPECT_EQ(r.report.picks.front().colour, "red");  // red before blue
}

TEST(Kitting, Demo2ShapesFillsTheBinWithExactlyTheOrder) {
  // All sizes 1x2 ... 2x6: each brick is released low in its own slot and the bin is counted
  // by perception at the rest posture; the simulator's truth must agree.
  const Order order = {{"red", 3}, {"blue", 3}};
  const KitRun r = Kit("demo2_shapes", 27, order);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
  EXPECT_EQ(r.bin_truth, order);
  EXPECT_EQ(r.report.delivered, order);
  EXPECT_EQ(r.report.limit_violations, 0);
}

// Demo2 seed 26: the probing push turned a red 2x3 by 26 deg; its top then read 9.6 mm in
// depth (the body's, not the studs') and the grasp went 1.7 mm lower than for the others,
// closed on nothing and threw the brick off the table: the order could not be met. The top is
// read at the studs whichever way a brick is turned.
TEST(Kitting, ABrickTurnedByItsProbeIsGraspedAtItsStudsHeight) {
  const Order order = {{"red", 3}, {"blue", 3}};
  const KitRun r = Kit("demo2_shapes", 26, order);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
  EXPECT_EQ(r.bin_truth, order);
  for (const PickRecord& p : r.report.picks)
    EXPECT_NE(p.outcome, "missed") << p.colour << " " << p.size;
}

TEST(Kitting, Demo3ClutterKitsOnlyRealBricksOfTheOrder) {
  // Touching bricks, near colours, cylinders, a tool and L/T shapes: the kit is exactly the
  // order by the simulator's truth, and what the controller says it delivered is true.
  const Order order = {{"red", 2}, {"blue", 2}};
  const KitRun r = Kit("demo3_clutter", 28, order);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
  EXPECT_EQ(r.bin_truth, order);
  EXPECT_EQ(r.report.delivered, order);
  EXPECT_EQ(r.report.limit_violations, 0);
}

TEST(Kitting, ATenBrickKitGetsASlotPerBrick) {
  // Ten bricks in twelve slots: none is let go on top of another, so the count holds.
  const Order order = {{"red", 5}, {"blue", 5}};
  const KitRun r = Kit("kit10", 2, order);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
  EXPECT_EQ(r.bin_truth, order);
  EXPECT_EQ(r.report.delivered, order);
}

TEST(Kitting, Demo4CobotWaitsForThePersonsBricks) {
  // The table starts with at most two of each colour; the rest are dropped by a person.
  const Order order = {{"red", 3}, {"blue", 3}};
  const KitRun r = Kit("demo4_cobot", 22, order);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
  EXPECT_EQ(r.bin_truth, order);
  EXPECT_EQ(r.report.limit_violations, 0);
}

TEST(Kitting, AShortfallEndsWithinTheWaitAndSaysSo) {
  const Order order = {{"red", 6}};  // demo1 has at most 4 red
  const KitRun r = Kit("demo1_simple", 23, order);
  EXPECT_FALSE(r.report.fulfilled);
  EXPECT_GT(r.report.shortfall.at("red"), 0);
  EXPECT_NE(r.report.stop_reason.find("not enough bricks"), std::string::npos);
  EXPECT_EQ(r.bin_truth.at("red"), 6 - r.report.shortfall.at("red"));
}

TEST(Kitting, CobotModeKeepsTheTcpSlow) {
  const Order order = {{"red", 1}};
  const KitRun full = Kit("demo1_simple", 24, order);
  const KitRun slow = Kit("demo1_simple", 24, order, "", true);
  EXPECT_TRUE(slow.report.fulfilled);
  EXPECT_EQ(slow.report.limit_violations, 0);
  EXPECT_GT(slow.report.mean_cycle_s, 1.5 * full.report.mean_cycle_s);
}

TEST(Kitting, SlipAndDropAreDetectedAndRecovered) {
  for (const char* fault : {"slip", "drop"}) {
    const Order order = {{"red", 2}};
    const KitRun r = Kit("demo1_simple", 25, order, fault);
    SCOPED_TRACE(fault);
    EXPECT_TRUE(r.fault_injected);
    EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
    EXPECT_EQ(r.bin_truth, order);
    bool seen = false;
    for (const PickRecord& p : r.report.picks)
      seen = seen || p.outcome == "slipped" || p.outcome == "dropped" || p.outcome == "missed";
    EXPECT_TRUE(seen) << "the controller noticed the lost brick";
  }
}

// A lost link at each stage of a pick: on the way down (nothing held), lifting, carrying it,
// lowering it into the bin. The arm reconnects, rises straight up and finishes the pick it was
// on; the kit is right and the report says it reconnected.
TEST(Kitting, ALostLinkIsReconnectedAndThePickUnderWayFinished) {
  const Order order = {{"red", 2}};
  for (const char* fault : {"disconnect:2", "disconnect:3", "disconnect:4", "disconnect:5"}) {
    SCOPED_TRACE(fault);
    const KitRun r = Kit("demo1_simple", 25, order, fault);
    EXPECT_TRUE(r.fault_injected);
    EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
    EXPECT_EQ(r.bin_truth, order);
    EXPECT_EQ(r.report.delivered, order);
    EXPECT_EQ(r.report.reconnects, 1);
    EXPECT_EQ(r.report.limit_violations, 0);
    int placed = 0;
    for (const PickRecord& p : r.report.picks) placed += p.outcome == "placed";
    EXPECT_EQ(placed, 2) << "the brick in the fingers at the loss was placed, not picked again";
  }
}

TEST(Kitting, ALostLinkStopsTheRunWhenReconnectingIsOff) {
  try {
    Kit("demo1_simple", 25, {{"red", 2}}, "disconnect:4", false, /*reconnect_attempts=*/0);
    FAIL() << "expected the lost link to end the run";
  } catch (const ConnectionLost& e) {
    EXPECT_NE(std::string(e.what()).find("connection lost"), std::string::npos) << e.what();
  }
}

// A right kit from regression seed `seed` whose bin count left something of a brick colour
// out, saying so in a warning that holds `warning`.
void ExpectRightKitLeavingOut(uint64_t seed, const Order& order, const std::string& warning) {
  const KitRun r = Kit("regression", seed, order);
  EXPECT_TRUE(Warned(r.report, warning))
      << "the scene no longer shows what is left out: this test needs another seed";
  ExpectRightKit(r, order);
}

// A brick that falls from the fingers late in the transfer lands in the bin, away from every
// slot. Its pieces are one fallen brick, weighed against the largest stocked brick (regression
// 12062 had a 2x6 leaning on a wall, seen as a 1x4 and a 1x2, counted as two). That seed no
// longer drops its 2x6 since pushes changed; here the drop is injected late in the transfer.
// (12062's injected drop stopped falling into the bin when rows one stud wide began to be
// split, session 19; 12064 is the next seed whose drop does, with no other warning.)
// The arm, stopped over the bin, hides the fallen brick from the count right after the drop;
// it is counted from home before anything more is picked (ec0d331). Without that count the
// next pick went for another red and found on its approach that none was needed (regression
// 12000-12119 with this drop: 82 of 120 trials made such a pick, and 12119 fell short).
TEST(Kitting, ABrickThatFellIntoTheBinCountsOnce) {
  const Order order = {{"red", 1}, {"blue", 2}};
  const KitRun r = Kit("regression", 12064, order, "drop:5");
  EXPECT_TRUE(r.fault_injected);
  ASSERT_TRUE(Warned(r.report, "fell from the fingers is in the bin"))
      << "the dropped brick no longer falls into the bin: pick another case";
  ExpectRightKit(r, order);
  for (const PickRecord& p : r.report.picks)
    EXPECT_NE(p.outcome, "not_needed") << "a " << p.colour << " pick went for a brick the bin "
                                       << "already held";
}

// Regression seed 12164: a blue 2x6 with a 1x2 touching its end lies 0.3 m from the base. A
// push towards the base shoved the 1x2 to 0.28 m, out of reach, and the kit fell short. Pushes
// now go the way that leaves more room inside the fence and the reach.
TEST(Kitting, APushKeepsBricksWithinReach) {
  const Order order = {{"red", 2}, {"blue", 2}};
  const KitRun r = Kit("regression", 12164, order);
  EXPECT_GE(r.report.pushes, 1);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
  EXPECT_EQ(r.bin_truth, order);
  for (const PickRecord& p : r.report.picks) EXPECT_NE(p.outcome, "unreachable");
}

// Regression seed 13189: two blue 1x2 side by side look like a 2x2, and the one push along
// the image's guess of its axis moved both together. Both were grasped as one 2x2 and the kit
// held two blue for one ordered, reported fulfilled. A square blob is pushed along both axes.
// With the outline fit (FitOutline) the run makes one push, and the blue kitted is a 1x2.
TEST(Kitting, ASquarePairIsProbedAlongBothAxes) {
  const Order order = {{"red", 1}, {"blue", 1}};
  const KitRun r = Kit("regression", 13189, order);
  EXPECT_GE(r.report.pushes, 1);
  ExpectRightKit(r, order);
}

// Regression seed 14186: the red 2x6 slid 5 cm from its slot, to 4 cm from the 2x3's, and was
// weighed against the 2x3 as two of them: a right kit stopped as over-filled. Bricks let go are
// matched to what the bin shows one to one, nearest first.
TEST(Kitting, ABrickThatSlidFromItsSlotIsNotTakenForItsNeighbour) {
  const Order order = {{"red", 2}, {"blue", 2}};
  const KitRun r = Kit("regression", 14186, order);
  ExpectRightKit(r, order);
}

// A kit as `brickkit run` makes it (the campaign's trial, the cell's own configuration).
KitRun Trial(const std::string& scene, uint64_t seed, const Order& order,
             const std::string& faults = "", std::ostream* progress = nullptr) {
  static const Chain chain = Chain::FromUrdfFile(SourcePath("models/panda/panda.urdf"));
  TrialSpec spec;
  spec.scene = LoadSceneSpec(SourcePath("scenes/" + scene + ".yaml"));
  spec.cell = LoadCellConfig(SourcePath("config/cell.yaml"));
  ApplyLayout(spec.scene, &spec.cell);
  spec.perception = DefaultPerceptionConfig();
  spec.chain = &chain;
  spec.order = order;
  spec.seed = seed;
  if (!faults.empty()) spec.faults = ParseFaultList(faults);
  spec.progress = progress;
  KitRun r;
  r.report = RunSimTrial(spec).report;
  r.bin_truth = r.report.bin_truth.value_or(Order{});
  return r;
}

// Regression seed 19068: a red 2x3 slipped from the fingers on the way and fell into the bin,
// beside the slot the next red (a 1x2) was let go at. The fallen 2x3 was weighed against the
// 1x2 as four of them: red 5 counted for a bin holding 3. A whole brick larger than the one
// let go, with no side the fingers closed on, counts once. (Since the outline fit weighs a
// narrower ring the slip no longer happens on its own there: the first red is let go 0.5 s
// into its transfer instead, and falls into the bin.)
TEST(Kitting, AFallenBrickBesideASlotIsCountedOnceNotAsMultiplesOfTheBrickLetGoThere) {
  const Order order = {{"red", 3}, {"blue", 2}};
  const KitRun r = Trial("regression", 19068, order, "drop:0.5");
  ExpectRightKit(r, order);
  ASSERT_TRUE(Warned(r.report, "fell from the fingers is in the bin"))
      << "the dropped brick no longer falls into the bin: pick another case";
}

// Regression seed 19068 with a drop: the first pick, a blue 1x4 beside a blue 2x4, lifts both,
// and both fall into the bin 0.5 s into the transfer. The first count after the drop sees one
// (the arm hides the other); the next sees two. Only the one held was counted as fallen, and
// the next blue pick over-filled the kit with a third. Each brick that touched the dropped one
// may have fallen with it: both are counted, and no blue is picked.
TEST(Kitting, BricksThatCameUpTogetherAndFellIntoTheBinAreAllCounted) {
  const Order order = {{"red", 3}, {"blue", 2}};
  const KitRun r = Trial("regression", 19068, order, "drop:0.5");
  ExpectRightKit(r, order);
  for (const PickRecord& p : r.report.picks)
    EXPECT_FALSE(p.colour == "blue" && p.outcome == "placed")
        << "a blue was placed: if the kit is right, the two no longer fall together (pick "
           "another case)";
  int fallen = 0;
  for (const std::string& w : r.report.warnings)
    fallen += w.find("blue brick that fell from the fingers is in the bin") != std::string::npos;
  EXPECT_EQ(fallen, 2);
}

// Clutter seed 26043: a red 2x4 beside two 1x4 side by side. The 2x4, probed with a push, held
// together and was kitted; the two 1x4, pushed later to the same place side by side, looked
// like a 2x4 and were taken for the one already probed: both went in as one, a fifth red in a
// kit of four reported as right. The probe is forgotten when its brick leaves the table.
TEST(Kitting, APairThatLooksLikeABrickProbedAndKittedIsProbedItself) {
  const Order order = {{"red", 4}, {"blue", 1}};
  const KitRun r = Trial("demo3_clutter", 26043, order);
  ExpectRightKit(r, order);
  EXPECT_GE(r.report.pushes, 3) << "the pair is no longer pushed there: pick another case";
}

// Regression seed 27082 with a lost link: a red 2x6, which two 2x3 end to end could be, is
// taken at one half, 13 mm off its centre. Let go with the TCP over a slot 34 mm inside the
// bin's wall, its far end reached the wall, and it was not in the bin after (red 2 let go, the
// bin showed 1). Its centre comes down over the slot.
TEST(Kitting, ABrickTakenAtOneHalfComesDownWithItsCentreOverItsSlot) {
  const Order order = {{"red", 2}, {"blue", 1}};
  const KitRun r = Trial("regression", 27082, order, "timeout");
  ExpectRightKit(r, order);
  bool six = false;
  for (const PickRecord& p : r.report.picks)
    six = six || (p.size == "2x6" && p.outcome == "placed");
  EXPECT_TRUE(six) << "no 2x6 is kitted here any more: pick another case";
}

// Clutter seed 16006: a red tool (a smooth bar the size of three bricks in a row) is no
// bricks to perception. Waiting for more red than the table holds, the controller pushed it
// twice as a blob of no brick size. It pushes clumps that may be bricks, not tools.
TEST(Kitting, AToolOfABricksColourIsNotPushedWhileWaitingForBricks) {
  const World world = GenerateWorld(LoadSceneSpec(SourcePath("scenes/demo3_clutter.yaml")), 16006);
  std::optional<Eigen::Vector2d> tool;
  for (const PlacedDistractor& d : world.distractors)
    if (d.kind == "tool" && d.colour == "red") tool = d.position.head<2>();
  ASSERT_TRUE(tool) << "the scene no longer has the red tool: this test needs another seed";
  std::ostringstream progress;
  const KitRun r = Trial("demo3_clutter", 16006, {{"red", 9}}, "", &progress);
  EXPECT_FALSE(r.report.fulfilled);
  EXPECT_GE(r.bin_truth.count("red") ? r.bin_truth.at("red") : 0, 3);
  std::istringstream lines(progress.str());
  int pushes = 0;
  for (std::string line; std::getline(lines, line);) {
    double x = 0, y = 0;
    const auto at = line.find(" at (");
    if (line.rfind("push:", 0) != 0 || at == std::string::npos ||
        std::sscanf(line.c_str() + at, " at (%lf, %lf)", &x, &y) != 2)
      continue;
    ++pushes;
    EXPECT_GT((Eigen::Vector2d(x, y) - *tool).norm(), 0.04) << line;
  }
  EXPECT_EQ(pushes, r.report.pushes);
}

// Regression seed 19048: the only red is a 2x6 and a 1x2 end to end, read as one long blob,
// with the 1x2's end 4 cm from the fence; pushing that end across would take it out. The
// other end is pushed instead, and the 2x6 then picked alone.
TEST(Kitting, AnEndToEndPairByTheFenceIsPushedAtItsOtherEnd) {
  const Order order = {{"red", 1}, {"blue", 1}};
  const KitRun r = Trial("regression", 19048, order);
  EXPECT_GE(r.report.pushes, 1);
  ExpectRightKit(r, order);
}

// Regression seed 19114: two red 2x4 side by side, probed along twice, ended end to end. That
// row took a third push, across (a blob pushed only the other way gets one); since the seams
// are read (perception/seam_cut.hpp) it is read as the row of two 2x4 it is after the two
// pushes along, and picked: the kit is right. (The third push has no case now.)
TEST(Kitting, ASideBySidePairPushedIntoARowIsPickedFromTheRow) {
  const Order order = {{"red", 1}, {"blue", 2}};
  const KitRun r = Trial("regression", 19114, order);
  EXPECT_GE(r.report.pushes, 2);
  ExpectRightKit(r, order);
}

// Regression seed 19124: the only red bricks, a 1x4 and a 2x4 end to end, were both given up
// after three misses each: the 1x4 was taken at its half by the 2x4, whose end the fingers met
// first. It is taken at its free half.
TEST(Kitting, ANarrowBrickAgainstAWiderOneIsTakenAtItsFreeEnd) {
  const Order order = {{"red", 1}, {"blue", 1}};
  const KitRun r = Trial("regression", 19124, order);
  ExpectRightKit(r, order);
  EXPECT_TRUE(r.report.errors.empty());
}

// Regression seed 21025: the last red, a 2x3 end to end with a 2x4, was shoved ahead of the
// pushed 2x4 to 1 mm past the fence, and was no candidate any more. A push whose stroke would
// shove what touches the blob out of the fence takes another stroke.
TEST(Kitting, APushDoesNotShoveATouchingBrickOutOfTheFence) {
  const Order order = {{"red", 2}, {"blue", 2}};
  const KitRun r = Trial("regression", 21025, order);
  EXPECT_GE(r.report.pushes, 1);
  ExpectRightKit(r, order);
}

// A brick on its side is kitted: a red 1x2 laid on its side in demo 1 (its two reds made
// 1x2s) is picked across its height and goes into the bin with the other.
// This was regression seed 21174's story: a red 1x2 put back fell on its side, and seen
// 16.1 x 11.1 mm it matched a flat 2x2, scored too low and was never picked (the reading is
// tested in perception's BrickOnItsSide). That run changed when the cluster fit took its yaw
// from the outline's edges: the 1x2 now lands standing on its end, and is rejected as no
// brick lying flat.
TEST(Kitting, ABrickOnItsSideIsReadOnItsSideAndKitted) {
  SceneSpec spec = LoadSceneSpec(SourcePath("scenes/demo1_simple.yaml"));
  for (BrickGroup& g : spec.bricks)
    if (g.colour == "red") g.count = {2, 2}, g.sizes = {"1x2"};
  CellConfig cell = LoadCellConfig(SourcePath("config/cell.yaml"));
  ApplyLayout(spec, &cell);
  cell.wait_s = 3;
  const Chain chain = Chain::FromUrdfFile(SourcePath("models/panda/panda.urdf"));
  const World world = GenerateWorld(spec, 1);
  SimCell sim(world, chain);
  for (const PlacedBrick& b : world.bricks) {
    if (b.colour != "red") continue;
    const Eigen::Vector3d at(b.position.x(), b.position.y(), 0.5 * b.size.width + 0.001);
    sim.world().MoveBrick(b.id, at, b.yaw, 0.5 * M_PI);
    break;
  }
  sim.Wait(0.5);
  const Backend backend{&sim.arm(), &sim.gripper(), &sim.camera(), nullptr, {}};
  KitController controller(backend, chain, cell, Perception(), [&](double t) { sim.Wait(t); });
  const Order order = {{"red", 2}, {"blue", 1}};
  KitRun r;
  r.report = controller.Run(order, KitRunOptions{});
  r.bin_truth = sim.truth().BinContents();
  ExpectRightKit(r, order);
}

// Fault campaign seed 22068 (every fault kind; this seed draws a lost link): a blue 2x2 fell
// from the fingers into the bin at its slot, and the red 2x6 was then let go on top of it. The
// 2x2 showed as two pieces either side of the 2x6 and was counted twice: a right kit reported
// as "the bin holds 2 blue". A dropped brick takes its slot. (Since a brick taken at one half
// comes down with its centre over its slot, the lost link no longer drops the blue here; a drop
// 0.5 s into its transfer does, into slot 0, and the red goes to slot 1.)
TEST(Kitting, ABrickDroppedOnItsWayToTheBinTakesItsSlot) {
  const Order order = {{"red", 1}, {"blue", 1}};
  const KitRun r = Trial("regression", 22068, order, "drop:0.5");
  ExpectRightKit(r, order);
  EXPECT_TRUE(Warned(r.report, "fell from the fingers is in the bin"));
}

// Regression seed 14033: the push that probed a red "2x2" left it against a 1x2, seen as a
// 2x3; the probe had been done here, so the 2x3 was taken as one brick and two reds came up as
// one. A blob seen as another size than when it was probed is probed again.
TEST(Kitting, ABlobSeenAsAnotherSizeAfterItsProbeIsProbedAgain) {
  const Order order = {{"red", 2}, {"blue", 2}};
  const KitRun r = Kit("regression", 14033, order);
  ExpectRightKit(r, order);
}

// Regression seed 23048: two blue 2x6 side by side, pushed apart; one is taken at one half (a
// 2x6 may be a 2x4 and a 2x2 end to end), swings upright in the pads, and was lowered into the
// bin until its end met the floor, which threw it out: the bin showed no blue, the run stopped
// unverified. A brick held off its centre is now let go with its hanging end clear of the floor.
TEST(Kitting, ABrickTakenAtOneHalfIsLetGoClearOfTheBinFloor) {
  const Order order = {{"red", 1}, {"blue", 1}};
  // A person's forearm lies over the pair at first: the campaign's wait of 8 s outlasts it.
  const KitRun r = Kit("regression", 23048, order, "", false, 2, 0, 8);
  EXPECT_GE(r.report.pushes, 1) << "the pair is no longer pushed apart: pick another case";
  ExpectRightKit(r, order);
}

// Regression seed 15116: a blue 2x2 and 1x2 end to end look like a 2x3. The probe pushed the
// end a quarter of the length in, across the seam, so both moved, and both went into the bin
// as one. The probe now meets only the last 7 mm of one end.
TEST(Kitting, AnEndToEndProbeMovesOnlyOneBrickOfAPair) {
  const Order order = {{"red", 2}, {"blue", 1}};
  const KitRun r = Kit("regression", 15116, order);
  EXPECT_GE(r.report.pushes, 1);
  ExpectRightKit(r, order);
}

// Regression seed 17119: under a warm light, 79 cm^2 of the bin along a wall is segmented as
// blue and was counted as ten blue bricks, stopping a right kit. A region four times the
// largest brick is left out of the count, with a warning.
TEST(Kitting, ABinRegionFarLargerThanAnyBrickIsNotCountedAsBricks) {
  ExpectRightKitLeavingOut(17119, {{"red", 1}, {"blue", 2}}, "in the bin is not bricks");
}

// Regression seed 22008 with a drop: the first red, a 1x2, falls into the bin. It is counted
// there as let go, and the kit is finished without replacing it. (At stop 24 the camera at home
// saw only a 6 px speck of it, and the run stopped: "the bin shows 3 bricks after 4 were
// released". Since the top is read at the studs, the path differs and the count at home sees
// it; no seed of regression 22000-22099 or 24000-24199 with drop or slip reaches that stop.)
// A regression trial with a drop whose brick falls into the bin: the report says so, the brick
// counts as part of the kit, and the kit is finished right.
void ExpectTheDroppedBrickCountedInTheBin(uint64_t seed, const Order& order) {
  const KitRun r = Trial("regression", seed, order, "drop");
  ASSERT_TRUE(Warned(r.report, "fell from the fingers is in the bin"))
      << "the dropped brick no longer falls into the bin: pick another case";
  EXPECT_EQ(r.bin_truth, order);
  EXPECT_TRUE(r.report.fulfilled) << r.report.stop_reason;
}

TEST(Kitting, ABrickSeenToFallInIsCountedAndNotReplaced) {
  ExpectTheDroppedBrickCountedInTheBin(22008, {{"red", 2}, {"blue", 2}});
}

// Regression seed 22019 with a freeze: the two frames after the first pick repeated the one
// before it, which showed the bin empty and the red 1x4 still beside a red 2x4. The pick had
// taken the 2x4 with the 1x4, and a third red was placed for an order of two (the bin's count
// at the end said so). A frame no newer than the last is taken again: the fresh one shows
// what came up, and it is put back.
TEST(Kitting, AStaleFrameIsTakenAgainBeforeItIsBelieved) {
  const Order order = {{"red", 2}, {"blue", 2}};
  const KitRun r = Trial("regression", 22019, order, "freeze");
  ASSERT_TRUE(Warned(r.report, "stale frame")) << "no stale frame: pick another case";
  ExpectRightKit(r, order);
}

// A camera repeating its frame for more than a second is a fault of the camera: the run stops
// (exit 3 from the command line) rather than act on what it showed.
TEST(Kitting, ACameraRepeatingItsFrameForASecondStopsTheRun) {
  try {
    Kit("regression", 22019, {{"red", 2}, {"blue", 2}}, "freeze:2", false, 2, 100);
    FAIL() << "the run went on with a frozen camera";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("the same frame"), std::string::npos) << e.what();
  }
}

// A person takes a kitted brick back out of the bin (the take fault, regression 22008, red 2
// blue 2): at home the bin shows 3 bricks after 4 were let go. Adding another could over-fill
// the kit if the count were wrong, so the run stops short and says the kit is not verified; it
// never claims the kit.
TEST(Kitting, AKittedBrickTakenOutOfTheBinStopsTheRunUnverified) {
  const Order order = {{"red", 2}, {"blue", 2}};
  const KitRun r = Trial("regression", 22008, order, "take");
  EXPECT_FALSE(r.report.fulfilled);
  EXPECT_EQ(r.bin_truth, (Order{{"red", 1}, {"blue", 2}}));
  EXPECT_NE(r.report.stop_reason.find("the bin shows 3 bricks after 4 were released"),
            std::string::npos)
      << r.report.stop_reason;
  bool unverified = false;
  for (const std::string& e : r.report.errors)
    unverified = unverified || e.find("the kit is not verified") != std::string::npos;
  EXPECT_TRUE(unverified);
}

// Regression seed 17119: a blue 2x3 pushed to probe it came apart into a 1x2 and a 2x2; the
// 2x2's own probe shoved it back against the 1x2, and the "2x3" it looked like again was
// picked, both bricks with it (a wrong kit, and the bin's count could not tell: its floor read
// blue there). Two bricks pushed back together are not picked as one.
TEST(Kitting, TwoBricksPushedBackTogetherAreNotPickedAsOne) {
  const Order order = {{"red", 1}, {"blue", 2}};
  const KitRun r = Kit("regression", 17119, order);
  EXPECT_TRUE(Warned(r.report, "pushed twice and not seen to hold together"))
      << "the scene no longer shows it: this test needs another seed";
  ExpectRightKit(r, order);
}

// Regression seed 19090: under a blue-tinted light, the shadows the walls cast on the bin's
// floor and the walls' faces show 25 specks of "blue". Each was taken for a piece of a fallen
// brick, and the count read 7 blue for 1. Depth puts them on the bin's floor and walls, so
// they are left out, with a warning.
TEST(Kitting, SpecksOnTheBinsFloorAndWallsAreNotBricks) {
  ExpectRightKitLeavingOut(19090, {{"red", 2}, {"blue", 1}},
                           "on the bin's floor or walls are not bricks");
}

}  // namespace
}  // namespace brickkit
