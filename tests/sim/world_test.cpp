// The world: objects resting by compliant contact, the grasp weld (lift and follow), release
// and settling in a bin. The arm is driven by a small resolved-rate loop written here.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <visp3/core/vpThetaUVector.h>

#include "vbc/sim/world.hpp"

namespace vbc::sim {
namespace {

const std::string kUrdf = std::string(VBC_ASSETS_DIR) + "/arm/vbc_arm.urdf";

ObjectConfig object(const std::string& name, ObjectShape shape, std::array<double, 3> size,
                    double x, double y, double yaw, int tag_id) {
  ObjectConfig o;
  o.name = name;
  o.class_name = shape_name(shape);
  o.shape = shape;
  o.size = size;
  o.tag.id = tag_id;
  o.tag.size = 0.02;
  o.w_M_o = rest_pose(o, x, y, yaw);
  return o;
}

SimConfig cell() {
  SimConfig c;
  c.arm.urdf_path = kUrdf;
  c.objects = {object("box", ObjectShape::kBox, {0.04, 0.04, 0.04}, 0.40, 0.0, 0.3, 1),
               object("can", ObjectShape::kCylinder, {0.045, 0, 0.06}, 0.35, 0.15, 0, 2),
               object("ball", ObjectShape::kSphere, {0.045, 0, 0}, 0.35, -0.15, 0, 3),
               object("pen", ObjectShape::kPen, {0.12, 0.02, 0}, 0.50, 0.1, 0.5, 4)};
  BinConfig bin;
  bin.name = "bin";
  bin.classes = {"box", "cylinder", "sphere", "pen"};
  bin.w_M_k = vpHomogeneousMatrix(0.2, -0.35, 0, 0, 0, 0);
  bin.tag.id = 10;
  c.bins = {bin};
  return c;
}

// Drives the flange so that the TCP reaches w_M_tcp_goal: damped least squares on e_J_e.
bool move_tcp(World& world, const vpHomogeneousMatrix& goal, double gripper, double max_time) {
  const vpHomogeneousMatrix e_M_tcp = world.w_M_e().inverse() * world.w_M_tcp();
  const vpHomogeneousMatrix w_M_ed = goal * e_M_tcp.inverse();
  const double dt = 0.01;
  for (double t = 0; t < max_time; t += dt) {
    const vpHomogeneousMatrix e_M_ed = world.w_M_e().inverse() * w_M_ed;
    vpColVector err(6);
    const vpThetaUVector tu(e_M_ed.getRotationMatrix());
    for (unsigned i = 0; i < 3; ++i) {
      err[i] = e_M_ed[i][3];
      err[i + 3] = tu[i];
    }
    if (err.frobeniusNorm() < 5e-4) {
      world.arm().command(vpColVector(6, 0.0), gripper);
      world.step(0.2);
      return true;
    }
    vpColVector v = 3.0 * err;
    const double lin = std::hypot(v[0], v[1], v[2]), ang = std::hypot(v[3], v[4], v[5]);
    const double scale = std::min({1.0, 0.25 / std::max(lin, 1e-12), 1.5 / std::max(ang, 1e-12)});
    v *= scale;
    const vpMatrix J = world.arm().e_J_e();
    vpMatrix JJt = J * J.t();
    for (unsigned i = 0; i < 6; ++i) JJt[i][i] += 1e-4;
    world.arm().command(J.t() * JJt.inverseByLU() * v, gripper);
    world.step(dt);
  }
  return false;
}

vpHomogeneousMatrix top_down(double x, double y, double z, double yaw) {
  // TCP z pointing down (-z world), x along yaw.
  return vpHomogeneousMatrix(vpTranslationVector(x, y, z),
                             vpRotationMatrix(vpRxyzVector(0, 0, yaw)) *
                                 vpRotationMatrix(vpRxyzVector(M_PI, 0, 0)));
}

// A step that needs more integrator steps than SimConfig::max_steps_per_call is a stall: it
// ends with SimulationStalled instead of running on; within the budget nothing is thrown.
TEST(World, StepPastTheStepBudgetIsAStall) {
  SimConfig c = cell();
  World fine(c);
  EXPECT_NO_THROW(fine.step(0.1));
  c.max_steps_per_call = 2;  // far fewer than 0.1 s of contact needs
  World stuck(c);
  EXPECT_THROW(stuck.step(0.1), SimulationStalled);
  c.max_steps_per_call = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(World, ObjectsRestOnTheTable) {
  SimConfig c = cell();
  c.sleep_resting_objects = false;  // the contact itself must hold them
  World world(c);
  std::vector<vpHomogeneousMatrix> before;
  for (std::size_t i = 0; i < world.object_count(); ++i) before.push_back(world.w_M_o(i));
  world.step(1.0);
  for (std::size_t i = 0; i < world.object_count(); ++i) {
    const vpHomogeneousMatrix M = world.w_M_o(i);
    EXPECT_LT((M.getTranslationVector() - before[i].getTranslationVector()).frobeniusNorm(), 1e-3)
        << world.config().objects[i].name;
    EXPECT_LT(world.object_speed(i), 1e-3) << world.config().objects[i].name;
    EXPECT_GT(M[2][2], 0.999) << world.config().objects[i].name;  // still upright
  }
}

TEST(World, RestingObjectsSleepAndStayAsleepUnderTheGripper) {
  World world(cell());
  world.step(1.0);
  for (std::size_t i = 0; i < world.object_count(); ++i) {
    EXPECT_TRUE(world.object_asleep(i)) << world.config().objects[i].name << " v " << world.object_speed(i) << " w " << world.object_angular_speed(i);
  }
  const vpHomogeneousMatrix w_M_box = world.w_M_o(0);
  // 4 cm above the box centre: only the grasp wakes it (sleep_wake_distance 0).
  ASSERT_TRUE(move_tcp(world, top_down(w_M_box[0][3], w_M_box[1][3], w_M_box[2][3] + 0.04, 0.3),
                       0.08, 5.0));
  EXPECT_TRUE(world.object_asleep(0));
  EXPECT_EQ((world.w_M_o(0).getTranslationVector() - w_M_box.getTranslationVector()).frobeniusNorm(), 0.0);
}

TEST(World, AWakeDistanceWakesTheObjectUnderTheGripper) {
  SimConfig c = cell();
  c.sleep_wake_distance = 0.05;
  World world(c);
  world.step(1.0);
  const vpHomogeneousMatrix w_M_box = world.w_M_o(0);
  // Within 5 cm of the box centre: the box wakes, the pen 14 cm away not.
  ASSERT_TRUE(move_tcp(world, top_down(w_M_box[0][3], w_M_box[1][3], w_M_box[2][3] + 0.04, 0.3),
                       0.08, 5.0));
  EXPECT_FALSE(world.object_asleep(0));
  EXPECT_TRUE(world.object_asleep(3));
}

// Above the cell's box (object 0, yaw 0.3), then down around it with the gripper open.
bool reach_box(World& world) {
  const vpHomogeneousMatrix w_M_box = world.w_M_o(0);
  const double x = w_M_box[0][3], y = w_M_box[1][3], z = w_M_box[2][3];
  return move_tcp(world, top_down(x, y, z + 0.12, 0.3), 0.08, 4.0) &&
         move_tcp(world, top_down(x, y, z, 0.3), 0.08, 3.0);
}

TEST(World, GraspedObjectLiftsFollowsAndSettlesInTheBin) {
  World world(cell());
  const vpHomogeneousMatrix w_M_box = world.w_M_o(0);
  const double yaw = 0.3, x = w_M_box[0][3], y = w_M_box[1][3], z = w_M_box[2][3];
  ASSERT_TRUE(reach_box(world));
  EXPECT_EQ(world.grasped_object(), -1);
  world.arm().command(vpColVector(6, 0.0), 0.0);
  world.step(0.5);
  ASSERT_EQ(world.grasped_object(), 0);
  EXPECT_TRUE(world.arm().holding());
  EXPECT_NEAR(world.arm().gripper_opening(), 0.04, 2e-3);  // pads rest on the 4 cm box
  const vpHomogeneousMatrix tcp_M_o = world.w_M_tcp().inverse() * world.w_M_o(0);

  ASSERT_TRUE(move_tcp(world, top_down(x, y, z + 0.15, yaw), 0.0, 3.0));
  EXPECT_NEAR(world.w_M_o(0)[2][3], z + 0.15, 3e-3);
  // Follows the gripper rigidly along a transport move.
  ASSERT_TRUE(move_tcp(world, top_down(0.2, -0.35, z + 0.15, 0.0), 0.0, 6.0));
  const vpHomogeneousMatrix tcp_M_o2 = world.w_M_tcp().inverse() * world.w_M_o(0);
  EXPECT_LT((tcp_M_o2.getTranslationVector() - tcp_M_o.getTranslationVector()).frobeniusNorm(),
            2e-3);
  EXPECT_NEAR(world.w_M_o(0)[0][3], 0.2, 3e-3);

  // Lower into the bin, release, retreat: the box falls, settles on the bin floor, upright.
  ASSERT_TRUE(move_tcp(world, top_down(0.2, -0.35, z + 0.01, 0.0), 0.0, 3.0));
  world.arm().command(vpColVector(6, 0.0), 0.08);
  world.step(0.3);
  EXPECT_EQ(world.grasped_object(), -1);
  ASSERT_TRUE(move_tcp(world, top_down(0.2, -0.35, z + 0.15, 0.0), 0.08, 3.0));
  world.step(1.0);
  const vpHomogeneousMatrix M = world.w_M_o(0);
  EXPECT_NEAR(M[0][3], 0.2, 0.01);
  EXPECT_NEAR(M[1][3], -0.35, 0.01);
  EXPECT_NEAR(M[2][3], 0.02, 1e-3);
  EXPECT_LT(world.object_speed(0), 1e-3);
  EXPECT_EQ(world.grasps_overloaded(), 0);  // a 0.1 kg box is far within the grip
}

// The slip fault: the held object drops out of the closed gripper, falls back to the table
// and is not grasped again until the gripper has opened; then a new close grasps it.
TEST(World, ASlippedGraspDropsTheObjectUntilTheGripperOpens) {
  World world(cell());
  const vpHomogeneousMatrix w_M_box = world.w_M_o(0);
  const double yaw = 0.3, x = w_M_box[0][3], y = w_M_box[1][3], z = w_M_box[2][3];
  ASSERT_TRUE(reach_box(world));
  world.arm().command(vpColVector(6, 0.0), 0.0);
  world.step(0.5);
  ASSERT_EQ(world.grasped_object(), 0);
  ASSERT_TRUE(move_tcp(world, top_down(x, y, z + 0.05, yaw), 0.0, 3.0));
  ASSERT_NEAR(world.w_M_o(0)[2][3], z + 0.05, 3e-3);
  world.slip_grasp();
  EXPECT_EQ(world.grasped_object(), -1);
  EXPECT_FALSE(world.arm().holding());
  world.step(1.0);  // the gripper stays closed around where it was
  EXPECT_EQ(world.grasped_object(), -1);
  EXPECT_NEAR(world.w_M_o(0)[2][3], z, 2e-3);  // back on the table
  // Open, go down again, close: grasped again.
  ASSERT_TRUE(move_tcp(world, top_down(world.w_M_o(0)[0][3], world.w_M_o(0)[1][3], z + 0.05, yaw), 0.08, 3.0));
  const vpHomogeneousMatrix w_M_box2 = world.w_M_o(0);
  const double yaw2 = yaw + vpThetaUVector((w_M_box.getRotationMatrix().t() * w_M_box2.getRotationMatrix()))[2];
  ASSERT_TRUE(move_tcp(world, top_down(w_M_box2[0][3], w_M_box2[1][3], z, yaw2), 0.08, 3.0));
  world.arm().command(vpColVector(6, 0.0), 0.0);
  world.step(0.5);
  EXPECT_EQ(world.grasped_object(), 0);
  world.slip_grasp();  // nothing held, nothing to do: no throw
  world.slip_grasp();
  EXPECT_EQ(world.grasped_object(), -1);
}

// The pads hold what their friction holds: 2 x friction 0.6 x the fingers' 20 N effort (URDF)
// = 24 N. A 0.8 kg box (7.8 N, and the test driver's jerky lift) is lifted; a 3 kg box
// (29.4 N) slips out as it leaves the table and stays there.
int lifted_box_held(double mass) {
  SimConfig c = cell();
  c.objects[0].mass = mass;
  World world(c);
  const vpHomogeneousMatrix w_M_box = world.w_M_o(0);
  const double x = w_M_box[0][3], y = w_M_box[1][3], z = w_M_box[2][3];
  EXPECT_TRUE(reach_box(world));
  world.arm().command(vpColVector(6, 0.0), 0.0);  // closes on it (the 3 kg box slips at once)
  world.step(0.5);
  EXPECT_TRUE(move_tcp(world, top_down(x, y, z + 0.10, 0.3), 0.0, 3.0));
  world.step(0.5);
  const bool up = world.w_M_o(0)[2][3] > z + 0.09;
  EXPECT_EQ(up, world.grasped_object() == 0) << "held and lifted go together";
  return up ? 1 : -world.grasps_overloaded();
}

TEST(World, TheGripHoldsWhatThePadsFrictionHolds) {
  EXPECT_EQ(lifted_box_held(0.8), 1);
  EXPECT_EQ(lifted_box_held(3.0), -1);  // let go once, by the load
}

// A held box pressed 3 cm into the table: the contact load breaks the grasp (the box is let
// go, back on the table) instead of stalling the integrator. Without the limit the weld holds
// the box in the table and the step stalls or the box stays held inside it.
TEST(World, AHeldObjectPressedIntoTheTableSlipsOutInsteadOfStalling) {
  for (const bool limit : {true, false}) {
    SCOPED_TRACE(limit ? "limit_load" : "no limit");
    SimConfig c = cell();
    c.grasp.limit_load = limit;
    if (!limit) c.max_steps_per_call = 1000;  // a stall sooner: the test is not a benchmark
    World world(c);
    const vpHomogeneousMatrix w_M_box = world.w_M_o(0);
    const double x = w_M_box[0][3], y = w_M_box[1][3], z = w_M_box[2][3];
    ASSERT_TRUE(reach_box(world));
    world.arm().command(vpColVector(6, 0.0), 0.0);
    world.step(0.5);
    ASSERT_EQ(world.grasped_object(), 0);
    bool stalled = false;
    try {
      move_tcp(world, top_down(x, y, z - 0.03, 0.3), 0.0, 1.5);
    } catch (const SimulationStalled&) {
      stalled = true;
    }
    if (limit) {
      EXPECT_FALSE(stalled);
      EXPECT_EQ(world.grasped_object(), -1);
      EXPECT_EQ(world.grasps_overloaded(), 1);
      world.step(0.5);
      EXPECT_NEAR(world.w_M_o(0)[2][3], z, 2e-3);  // resting on the table again
    } else {
      EXPECT_TRUE(stalled || world.grasped_object() == 0);
      EXPECT_EQ(world.grasps_overloaded(), 0);
    }
  }
}

TEST(World, ObjectOutsideThePadsIsNotGrasped) {
  World world(cell());
  const vpHomogeneousMatrix w_M_box = world.w_M_o(0);
  // 3 cm beside the box: closing the fingers must not weld it.
  ASSERT_TRUE(move_tcp(world, top_down(w_M_box[0][3], w_M_box[1][3] + 0.03, w_M_box[2][3], 0.3),
                       0.08, 5.0));
  world.arm().command(vpColVector(6, 0.0), 0.0);
  world.step(0.5);
  EXPECT_EQ(world.grasped_object(), -1);
}

// A pen may be held off-centre along its length, the pads at least end_margin from its end.
bool pen_grasped_at(double along) {
  World world(cell());
  const vpHomogeneousMatrix w_M_pen = world.w_M_o(3);
  const double yaw = std::atan2(w_M_pen[1][0], w_M_pen[0][0]);
  const double x = w_M_pen[0][3] + along * std::cos(yaw), y = w_M_pen[1][3] + along * std::sin(yaw);
  // pads closing across the pen: TCP x along the pen's y
  EXPECT_TRUE(move_tcp(world, top_down(x, y, w_M_pen[2][3] + 0.1, yaw + M_PI / 2), 0.08, 5.0));
  EXPECT_TRUE(move_tcp(world, top_down(x, y, w_M_pen[2][3], yaw + M_PI / 2), 0.08, 3.0));
  world.arm().command(vpColVector(6, 0.0), 0.0);
  world.step(0.5);
  return world.grasped_object() == 3;
}

TEST(World, PenHeldOffCentreAlongItsLength) {
  const SimConfig c = cell();
  const double limit = 0.5 * c.objects[3].size[0] - c.grasp.end_margin;  // 4.5 cm
  EXPECT_TRUE(pen_grasped_at(-0.03));
  EXPECT_TRUE(pen_grasped_at(limit - 0.005));
  EXPECT_FALSE(pen_grasped_at(limit + 0.005));
}

}  // namespace
}  // namespace vbc::sim
