// PickPlaceSkill against a kinematic cell written here: a free-flying flange (e_J_e = I, so
// the joint velocities are the flange twist in the flange frame), a wrist camera mounted like
// the bundled arm's, a perfect tag detector (projection, visible only inside the image), a
// gripper that closes at finite speed and grasps when the TCP is at the object, and objects
// that drop straight down when released.

#include "vbc/control/pick_place_skill.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>

#include "servo_test_util.hpp"

namespace vbc::control {
namespace {

using internal::angle_of;
using internal::max_abs;
using internal::test_camera;

constexpr double kPeriod = 0.04;
constexpr double kTag = 0.03;       // object tag
constexpr double kBinTag = 0.06;    // bin tag
constexpr double kBoxHeight = 0.05;
constexpr double kBoxWidth = 0.04;

// Wrist camera and TCP as on assets/arm/vbc_arm.urdf (camera 6 cm off-axis, tilted 0.2 rad
// toward the approach axis).
const vpHomogeneousMatrix kEMc(0.0, -0.06, 0.03, -0.2, 0.0, 0.0);
const vpHomogeneousMatrix kEMg(0.0, 0.0, 0.15, 0.0, 0.0, 0.0);

SkillConfig test_config() {
  SkillConfig c;
  c.servo.tag_size = kTag;
  c.servo.period = kPeriod;
  c.bin_tag_size = kBinTag;
  c.grasp_height = -kBoxHeight / 2;  // pads around the middle of the box
  return c;
}

std::array<vpPoint, 4> corners(double size) {
  const double h = size / 2;
  return {vpPoint(-h, -h, 0), vpPoint(h, -h, 0), vpPoint(h, h, 0), vpPoint(-h, h, 0)};
}

TagView view(const vpHomogeneousMatrix& c_M_t, double size) {
  TagView v;
  v.c_M_t = c_M_t;
  v.visible = true;
  auto pts = corners(size);
  for (std::size_t i = 0; i < 4; ++i) {
    pts[i].track(c_M_t);
    if (pts[i].get_Z() < 0.02) v.visible = false;
    vpMeterPixelConversion::convertPoint(test_camera(), pts[i].get_x(), pts[i].get_y(),
                                         v.corners_px[i]);
    const auto& p = v.corners_px[i];
    if (p.get_u() < 0 || p.get_u() > 639 || p.get_v() < 0 || p.get_v() > 479) v.visible = false;
  }
  return v;
}

struct Cell {
  vpHomogeneousMatrix w_M_e;
  vpHomogeneousMatrix w_M_o;  // object centre, tag on top (z up)
  vpHomogeneousMatrix w_M_k;  // bin tag on the bin floor
  double opening = 0.08;
  bool holding = false;
  bool gripper_works = true;
  bool bin_hint = true;  // a scene camera's estimate of the bin tag (here exact)
  bool tag_on_top = true;  // false: the wrist camera sees no target tag; an exact estimate instead
  vpHomogeneousMatrix e_M_o;  // while held
  vpHomogeneousMatrix g_M_o_at_grasp;
  bool grasped_once = false;

  vpHomogeneousMatrix w_M_t() const { return w_M_o * vpHomogeneousMatrix(0, 0, kBoxHeight / 2, 0, 0, 0); }

  SkillObservation observe() const {
    SkillObservation o;
    const vpHomogeneousMatrix c_M_w = (w_M_e * kEMc).inverse();
    o.target = view(c_M_w * w_M_t(), kTag);
    o.bin = view(c_M_w * w_M_k, kBinTag);
    o.gripper_opening = opening;
    o.holding = holding;
    o.e_J_e.eye(6);
    o.b_M_e = w_M_e;
    if (bin_hint) o.b_M_bin = w_M_k;
    if (!tag_on_top) {
      o.target.visible = false;
      if (!holding) o.b_M_target = w_M_t();
    }
    return o;
  }

  void step(const SkillCommand& cmd) {
    w_M_e = w_M_e * vpExponentialMap::direct(cmd.qdot, kPeriod);
    // gripper: 0.2 m/s toward the command, stopped by the box when it is between the pads
    const double target = cmd.gripper;
    const double step = 0.2 * kPeriod;
    opening += std::clamp(target - opening, -step, step);
    const vpHomogeneousMatrix g_M_o = (w_M_e * kEMg).inverse() * w_M_o;
    const bool between = std::fabs(g_M_o[0][3]) < 0.01 && std::fabs(g_M_o[1][3]) < 0.01 &&
                         std::fabs(g_M_o[2][3]) < 0.015;
    if (gripper_works && between && !holding && opening <= kBoxWidth && target < kBoxWidth) {
      holding = true;
      e_M_o = w_M_e.inverse() * w_M_o;
      if (!grasped_once) g_M_o_at_grasp = g_M_o;
      grasped_once = true;
    }
    if (holding) {
      opening = std::max(opening, kBoxWidth);
      w_M_o = w_M_e * e_M_o;
      if (target > kBoxWidth + 0.005) {  // released: drops straight down onto the floor
        holding = false;
        w_M_o[2][3] = kBoxHeight / 2;
      }
    }
  }
};

Cell standard_cell() {
  Cell cell;
  cell.w_M_o = vpHomogeneousMatrix(0.40, 0.05, kBoxHeight / 2, 0, 0, 0.4);
  cell.w_M_k = vpHomogeneousMatrix(0.10, 0.40, 0.01, 0, 0, -0.3);
  // Flange 0.30 m above the object, roughly pointing down, somewhat off.
  const vpHomogeneousMatrix w_M_g(0.43, 0.02, kBoxHeight + 0.30, M_PI, 0.1, 0.3);
  cell.w_M_e = w_M_g * kEMg.inverse();
  return cell;
}

struct Episode {
  std::vector<Phase> done;  // phases completed, in order
  std::vector<int> done_at; // the tick each was completed at
  bool failed = false;
  SkillCommand last;
  int ticks = 0;
};

// The scripted driver: start at approach, move on when a phase is done.
Episode run_episode(PickPlaceSkill& skill, Cell& cell, int max_ticks = 5000) {
  Episode ep;
  Phase phase = Phase::kApproach;
  vpColVector prev(6, 0.0);
  for (; ep.ticks < max_ticks; ++ep.ticks) {
    const SkillCommand cmd = skill.tick(cell.observe(), phase);
    EXPECT_EQ(cmd.phase, phase);
    EXPECT_LE(max_abs(cmd.qdot - prev), skill.config().servo.max_joint_acceleration * kPeriod * (1 + 1e-9))
        << phase_name(phase) << " tick " << ep.ticks;
    EXPECT_LE(max_abs(cmd.qdot), skill.config().servo.max_joint_velocity * (1 + 1e-12));
    prev = cmd.qdot;
    ep.last = cmd;
    cell.step(cmd);
    if (cmd.status == SkillStatus::kFailed) {
      ep.failed = true;
      break;
    }
    if (cmd.status == SkillStatus::kPhaseDone) {
      ep.done.push_back(phase);
      ep.done_at.push_back(ep.ticks);
      const auto next = next_phase(phase);
      if (!next) break;
      phase = *next;
    }
  }
  return ep;
}

TEST(PickPlaceSkill, FullPickPlaceVisitsThePhasesInOrderAndPlacesTheObject) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  const Episode ep = run_episode(skill, cell);
  ASSERT_FALSE(ep.failed) << phase_name(ep.last.phase) << " " << failure_name(ep.last.failure);
  std::vector<Phase> all;
  for (std::size_t i = 0; i < kPhaseCount; ++i) all.push_back(static_cast<Phase>(i));
  EXPECT_EQ(ep.done, all);
  // Grasp alignment (ground truth): the TCP at the box centre, pads square to the box (a box
  // is symmetric under a half turn).
  ASSERT_TRUE(cell.grasped_once);
  EXPECT_LT(cell.g_M_o_at_grasp.getTranslationVector().frobeniusNorm(), 0.004);
  const double yaw = std::atan2(cell.g_M_o_at_grasp[1][0], cell.g_M_o_at_grasp[0][0]);
  EXPECT_LT(std::min(std::fabs(yaw), M_PI - std::fabs(yaw)), vpMath::rad(1.5));
  // In the bin: the box landed under the place pose, near the bin tag.
  EXPECT_FALSE(cell.holding);
  const double dx = cell.w_M_o[0][3] - cell.w_M_k[0][3], dy = cell.w_M_o[1][3] - cell.w_M_k[1][3];
  EXPECT_LT(std::hypot(dx, dy), 0.01);
  // Retreat ended above the bin, gripper open.
  EXPECT_EQ(ep.last.gripper, test_config().gripper_open);
}

// A blind task (an object lying on its side, no tag on top): approach and pre-grasp move
// straight to their goals from the estimate alone, and the pick-and-place completes as with a
// tag, the grasp at the estimated centre (ground truth).
TEST(PickPlaceSkill, ABlindTaskGraspsFromTheEstimateWithoutATag) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  SkillTask task;
  task.grasp_height = -kBoxHeight / 2;
  task.blind = true;
  skill.set_task(task);
  Cell cell = standard_cell();
  cell.tag_on_top = false;
  const Episode ep = run_episode(skill, cell);
  ASSERT_FALSE(ep.failed) << phase_name(ep.last.phase) << " " << failure_name(ep.last.failure);
  EXPECT_EQ(ep.done.size(), kPhaseCount);
  ASSERT_TRUE(cell.grasped_once);
  EXPECT_LT(cell.g_M_o_at_grasp.getTranslationVector().frobeniusNorm(), 0.004);
  const double dx = cell.w_M_o[0][3] - cell.w_M_k[0][3], dy = cell.w_M_o[1][3] - cell.w_M_k[1][3];
  EXPECT_LT(std::hypot(dx, dy), 0.01);
  // Without the blind flag the same cell fails: pre-grasp needs the tag in the wrist image.
  PickPlaceSkill seeing(test_config(), test_camera(), kEMc, kEMg);
  Cell again = standard_cell();
  again.tag_on_top = false;
  EXPECT_TRUE(run_episode(seeing, again).failed);
}

TEST(PickPlaceSkill, TwentySeededCellsAllSucceed) {
  SkillTask task;
  task.grasp_height = -kBoxHeight / 2;
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 20; ++i) {
    Cell cell;
    cell.w_M_o = vpHomogeneousMatrix(0.40 + 0.05 * u(rng), 0.05 + 0.05 * u(rng), kBoxHeight / 2, 0,
                                     0, M_PI * u(rng));
    cell.w_M_k = vpHomogeneousMatrix(0.10 + 0.05 * u(rng), 0.40 + 0.05 * u(rng), 0.01, 0, 0,
                                     M_PI * u(rng));
    const vpHomogeneousMatrix w_M_g(cell.w_M_o[0][3] + 0.03 * u(rng), cell.w_M_o[1][3] + 0.03 * u(rng),
                                    kBoxHeight + 0.28 + 0.04 * u(rng), M_PI + 0.1 * u(rng),
                                    0.1 * u(rng), 0.5 * u(rng));
    cell.w_M_e = w_M_g * kEMg.inverse();
    PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
    skill.set_task(task);
    const Episode ep = run_episode(skill, cell);
    EXPECT_FALSE(ep.failed) << "cell " << i << ": " << phase_name(ep.last.phase) << " "
                            << failure_name(ep.last.failure);
    EXPECT_EQ(ep.done.size(), kPhaseCount) << "cell " << i;
    EXPECT_LT(cell.g_M_o_at_grasp.getTranslationVector().frobeniusNorm(), 0.004) << "cell " << i;
    const double dx = cell.w_M_o[0][3] - cell.w_M_k[0][3], dy = cell.w_M_o[1][3] - cell.w_M_k[1][3];
    EXPECT_LT(std::hypot(dx, dy), 0.01) << "cell " << i;
  }
}

TEST(PickPlaceSkill, PlacesAtTheTasksPlacePointBesideTheBinTag) {
  // As in the simulated cell: the bin's tag lies on the table in front of the bin.
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  SkillTask task;
  task.grasp_height = -kBoxHeight / 2;
  task.tag_M_place = vpHomogeneousMatrix(0.0, 0.09, 0.0, 0, 0, 0);
  skill.set_task(task);
  Cell cell = standard_cell();
  const Episode ep = run_episode(skill, cell);
  ASSERT_FALSE(ep.failed) << phase_name(ep.last.phase) << " " << failure_name(ep.last.failure);
  const vpHomogeneousMatrix w_M_p = cell.w_M_k * task.tag_M_place;
  EXPECT_LT(std::hypot(cell.w_M_o[0][3] - w_M_p[0][3], cell.w_M_o[1][3] - w_M_p[1][3]), 0.01);
}

// transport_yaw(): among the yaws that keep the bin tag in view, the least turn of the tool
// about its approach axis, and never one that takes the last joint near its limit (the servo
// takes the short way round, so a yaw chosen for the view alone lets that joint drift).
TEST(PickPlaceSkill, TransportYawTurnsTheToolLeastAndKeepsTheLastJointInRange) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  cell.w_M_e = cell.w_M_e * vpHomogeneousMatrix(0, 0, 0, 0, 0, 2.0);  // the tool turned away
  SkillObservation obs = cell.observe();
  obs.q = vpColVector(6, 0.0);
  obs.q_min = vpColVector(6, -2 * M_PI);
  obs.q_max = vpColVector(6, 2 * M_PI);
  const SkillConfig& c = skill.config();
  const vpHomogeneousMatrix g_M_c = kEMg.inverse() * kEMc;
  auto goal_c_M_t = [&](double yaw) { return skill.desired_tag_pose(c.transport_height, vpHomogeneousMatrix(), yaw); };
  auto turn = [&](double yaw) {  // of the TCP about its z, from now to the goal of this yaw
    const vpHomogeneousMatrix w_M_goal = cell.w_M_k * goal_c_M_t(yaw).inverse() * g_M_c.inverse();
    const vpHomogeneousMatrix g_M_goal = (cell.w_M_e * kEMg).inverse() * w_M_goal;
    return std::atan2(g_M_goal[1][0], g_M_goal[0][0]);
  };
  auto in_view = [&](double yaw) { return view(goal_c_M_t(yaw), kBinTag).visible; };

  const double free = skill.transport_yaw(&obs);
  EXPECT_TRUE(in_view(free));
  double least = HUGE_VAL;  // an independent, finer search
  for (int i = 0; i < 720; ++i) {
    const double yaw = i * 2 * M_PI / 720;
    if (in_view(yaw)) least = std::min(least, std::fabs(turn(yaw)));
  }
  EXPECT_LE(std::fabs(turn(free)), least + 2 * M_PI / 72);
  EXPECT_GT(std::fabs(turn(skill.transport_yaw())), std::fabs(turn(free)));  // view alone

  // The last joint already inside its margin: the yaw chosen turns it back out, either side.
  const double margin = c.transport_joint_margin;
  for (const double q_last : {obs.q_max[5] - margin + 0.2, obs.q_min[5] + margin - 0.2}) {
    obs.q[5] = q_last;
    const double yaw = skill.transport_yaw(&obs);
    EXPECT_TRUE(in_view(yaw));
    EXPECT_LE(q_last + turn(yaw), obs.q_max[5] - margin) << q_last;
    EXPECT_GE(q_last + turn(yaw), obs.q_min[5] + margin) << q_last;
  }
}

// SkillTask::grasp_offset shifts the end of descend along TCP y toward the wrist camera (the
// camera is at flange y < 0 here); SkillTask::place_height is the TCP's height over the bin
// tag at the end of place.
TEST(PickPlaceSkill, DescendEndsOffsetTowardTheCameraAndPlaceAtItsHeight) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  SkillTask task;
  task.grasp_height = -kBoxHeight / 2;
  task.grasp_offset = 0.006;  // within the test cell's grasp tolerance (1 cm)
  task.place_height = 0.04;
  skill.set_task(task);
  Cell cell = standard_cell();
  Phase phase = Phase::kApproach;
  vpHomogeneousMatrix g_M_t_after_descend, k_M_g_after_place;
  for (int tick = 0; tick < 5000; ++tick) {
    const SkillCommand cmd = skill.tick(cell.observe(), phase);
    cell.step(cmd);
    ASSERT_NE(cmd.status, SkillStatus::kFailed) << phase_name(phase);
    if (cmd.status != SkillStatus::kPhaseDone) continue;
    const vpHomogeneousMatrix w_M_g = cell.w_M_e * kEMg;
    if (phase == Phase::kDescend) g_M_t_after_descend = w_M_g.inverse() * cell.w_M_t();
    if (phase == Phase::kPlace) {
      k_M_g_after_place = cell.w_M_k.inverse() * w_M_g;
      break;
    }
    phase = *next_phase(phase);
  }
  ASSERT_EQ(phase, Phase::kPlace);
  EXPECT_NEAR(g_M_t_after_descend[1][3], 0.006, 1.5e-3);  // the tag is away from the camera
  EXPECT_NEAR(g_M_t_after_descend[0][3], 0.0, 1.5e-3);
  EXPECT_NEAR(k_M_g_after_place[2][3], 0.04, 3e-3);
}

// With the held object's size given, transport keeps the bin tag (and its white border) out of
// the part of the wrist image the object covers: checked against the object's box projected here.
TEST(PickPlaceSkill, TransportYawKeepsTheBinTagClearOfTheHeldObject) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  SkillTask task;
  task.grasp_height = -kBoxHeight / 2;
  task.tag_M_place = vpHomogeneousMatrix(0.0, 0.09, 0.0, 0, 0, 0);
  task.grasp_offset = 0.02;
  task.held_half_extents = {0.017, 0.04, 0.017};  // a pen across the pads, 2 cm off-centre
  const vpHomogeneousMatrix c_M_g = (kEMg.inverse() * kEMc).inverse();
  double u_lo = HUGE_VAL, u_hi = -HUGE_VAL, v_lo = HUGE_VAL, v_hi = -HUGE_VAL;
  for (int k = 0; k < 8; ++k) {  // the camera is at TCP y < 0: the pen's centre at y = +2 cm
    vpPoint p((k & 1 ? 1 : -1) * 0.017, 0.02 + (k & 2 ? 1 : -1) * 0.04, (k & 4 ? 1 : -1) * 0.017);
    p.track(c_M_g);
    vpImagePoint ip;
    vpMeterPixelConversion::convertPoint(test_camera(), p.get_x(), p.get_y(), ip);
    u_lo = std::min(u_lo, ip.get_u()), u_hi = std::max(u_hi, ip.get_u());
    v_lo = std::min(v_lo, ip.get_v()), v_hi = std::max(v_hi, ip.get_v());
  }
  auto clear_of_pen = [&](double yaw) {
    vpHomogeneousMatrix t_M_p = task.tag_M_place;
    for (unsigned i = 0; i < 3; ++i) t_M_p[i][3] *= skill.config().transport_fraction;
    const TagView v = view(skill.desired_tag_pose(skill.config().transport_height, t_M_p, yaw), kBinTag * 1.25);
    for (const vpImagePoint& p : v.corners_px) {
      if (p.get_u() > u_lo && p.get_u() < u_hi && p.get_v() > v_lo && p.get_v() < v_hi) return false;
    }
    return v.visible;
  };
  skill.set_task(task);
  EXPECT_TRUE(clear_of_pen(skill.transport_yaw()));
  task.held_half_extents = {0, 0, 0};
  skill.set_task(task);
  EXPECT_FALSE(clear_of_pen(skill.transport_yaw()));  // the best view alone lands on the pen
}

// A homing move sent the last command: the skill takes over from it within its acceleration
// limit (from its own stale command it jumped by up to 2 % more than the limit allows).
TEST(PickPlaceSkill, TakesOverFromAnotherControllersCommandWithinTheAccelerationLimit) {
  Cell cell = standard_cell();
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  SkillCommand first = skill.tick(cell.observe(), Phase::kApproach);  // from rest
  const double step = skill.config().servo.max_joint_acceleration * kPeriod;
  EXPECT_LE(max_abs(first.qdot), step * (1 + 1e-9));
  // Another controller moved the arm meanwhile at these speeds.
  vpColVector homing(6, 0.0);
  homing[0] = 0.3;
  homing[4] = -0.2;
  skill.reset();
  skill.continue_from(homing);
  const SkillCommand next = skill.tick(cell.observe(), Phase::kApproach);
  EXPECT_LE(max_abs(next.qdot - homing), step * (1 + 1e-9));
  // A non-finite command in force is ignored.
  vpColVector bad(6, 0.0);
  bad[2] = std::nan("");
  skill.continue_from(bad);
  const SkillCommand after = skill.tick(cell.observe(), Phase::kApproach);
  EXPECT_LE(max_abs(after.qdot - next.qdot), step * (1 + 1e-9));
}

TEST(PickPlaceSkill, RejectsABadTask) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  SkillTask task;
  task.grasp_height = 0.5;
  EXPECT_THAT([&] { skill.set_task(task); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "SkillTask::grasp_height = 0.5. Violated constraint: grasp_height < SkillConfig::pre_grasp_height")));
  task = SkillTask{};
  task.tag_M_place[0][0] = 2;
  EXPECT_THROW(skill.set_task(task), std::invalid_argument);
}

TEST(PickPlaceSkill, GripperCommandFollowsThePhase) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  const SkillConfig c = test_config();
  Cell cell = standard_cell();
  for (std::size_t i = 0; i < kPhaseCount; ++i) {
    const Phase p = static_cast<Phase>(i);
    const bool closed = p == Phase::kGrasp || p == Phase::kLift || p == Phase::kTransport ||
                        p == Phase::kPlace;
    EXPECT_EQ(skill.tick(cell.observe(), p).gripper, closed ? c.gripper_closed : c.gripper_open)
        << phase_name(p);
  }
}

TEST(PickPlaceSkill, PhaseTimesOutAtItsLimit) {
  SkillConfig c = test_config();
  c.phase_timeout[static_cast<std::size_t>(Phase::kGrasp)] = 1.0;
  PickPlaceSkill skill(c, test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  cell.gripper_works = false;  // never holds
  int ticks = 0;
  SkillCommand cmd;
  do {
    cmd = skill.tick(cell.observe(), Phase::kGrasp);
    cell.step(cmd);
    ++ticks;
  } while (cmd.status != SkillStatus::kFailed && ticks < 1000);
  EXPECT_EQ(cmd.failure, SkillFailure::kTimeout);
  EXPECT_EQ(ticks, 26);  // 25 ticks = 1.0 s are allowed
  EXPECT_NEAR(cmd.phase_time, 1.04, 1e-9);
  // Failed is sticky and still; asking for another phase starts afresh.
  EXPECT_EQ(skill.tick(cell.observe(), Phase::kGrasp).status, SkillStatus::kFailed);
  EXPECT_NE(skill.tick(cell.observe(), Phase::kRelease).status, SkillStatus::kFailed);
}

TEST(PickPlaceSkill, EachPhaseHasItsOwnTimeout) {
  // A target that cannot be reached in time: pre-grasp with 0.2 s.
  SkillConfig c = test_config();
  c.phase_timeout[static_cast<std::size_t>(Phase::kPreGrasp)] = 0.2;
  PickPlaceSkill skill(c, test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  SkillCommand cmd;
  for (int k = 0; k < 6; ++k) {
    cmd = skill.tick(cell.observe(), Phase::kPreGrasp);
    cell.step(cmd);
    EXPECT_EQ(cmd.status, k < 5 ? SkillStatus::kRunning : SkillStatus::kFailed) << k;
  }
  EXPECT_EQ(cmd.failure, SkillFailure::kTimeout);
}

TEST(PickPlaceSkill, LostFeaturesHoldStillThenFailThePhase) {
  SkillConfig c = test_config();
  c.max_lost_frames = 8;
  PickPlaceSkill skill(c, test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  for (int k = 0; k < 15; ++k) cell.step(skill.tick(cell.observe(), Phase::kPreGrasp));
  SkillObservation blind = cell.observe();
  ASSERT_TRUE(blind.target.visible);
  blind.target.visible = false;
  // A short dropout: hold (braking), then resume.
  double speed = 1e9;
  for (int k = 1; k <= 5; ++k) {
    const SkillCommand cmd = skill.tick(blind, Phase::kPreGrasp);
    EXPECT_EQ(cmd.status, SkillStatus::kHolding);
    EXPECT_EQ(cmd.lost_frames, k);
    EXPECT_LE(max_abs(cmd.qdot), speed);
    speed = max_abs(cmd.qdot);
    cell.step(cmd);
  }
  SkillCommand back = skill.tick(cell.observe(), Phase::kPreGrasp);
  EXPECT_EQ(back.status, SkillStatus::kRunning);
  EXPECT_EQ(back.lost_frames, 0);
  cell.step(back);
  // A long one: fails on the max_lost_frames-th frame, standing still by then.
  blind = cell.observe();
  blind.target.visible = false;
  for (int k = 1; k <= 8; ++k) {
    const SkillCommand cmd = skill.tick(blind, Phase::kPreGrasp);
    EXPECT_EQ(cmd.status, k < 8 ? SkillStatus::kHolding : SkillStatus::kFailed) << k;
    if (k == 8) {
      EXPECT_EQ(cmd.failure, SkillFailure::kFeaturesLost);
    }
  }
  const SkillCommand after = skill.tick(blind, Phase::kPreGrasp);
  EXPECT_EQ(after.status, SkillStatus::kFailed);
  EXPECT_EQ(max_abs(after.qdot), 0.0);  // still
}

TEST(PickPlaceSkill, TransportWithoutAnyBinEstimateHoldsThenFails) {
  SkillConfig c = test_config();
  c.max_lost_frames = 6;
  PickPlaceSkill skill(c, test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  cell.bin_hint = false;  // never seen, no estimate
  SkillCommand cmd;
  for (int k = 1; k <= 6; ++k) {
    cmd = skill.tick(cell.observe(), Phase::kTransport);
    EXPECT_EQ(cmd.status, k < 6 ? SkillStatus::kHolding : SkillStatus::kFailed);
    EXPECT_EQ(max_abs(cmd.qdot), 0.0);  // started at rest, stays at rest
  }
  EXPECT_EQ(cmd.failure, SkillFailure::kFeaturesLost);
}

TEST(PickPlaceSkill, SteersTowardAnOutOfViewBinThenServos) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  ASSERT_FALSE(cell.observe().bin.visible);
  SkillCommand cmd;
  int steering = 0, servoing = 0;
  for (int k = 0; k < 600 && cmd.status != SkillStatus::kPhaseDone; ++k) {
    cmd = skill.tick(cell.observe(), Phase::kTransport);
    ASSERT_NE(cmd.status, SkillStatus::kFailed) << failure_name(cmd.failure);
    (cmd.servoing ? servoing : steering) += 1;
    cell.step(cmd);
  }
  EXPECT_EQ(cmd.status, SkillStatus::kPhaseDone);
  EXPECT_GT(steering, 0);
  EXPECT_GT(servoing, 0);
  // the TCP ended transport_height above the bin tag (ground truth)
  const vpHomogeneousMatrix k_M_g = cell.w_M_k.inverse() * cell.w_M_e * kEMg;
  EXPECT_NEAR(k_M_g[2][3], test_config().transport_height, 0.005);
  EXPECT_LT(std::hypot(k_M_g[0][3], k_M_g[1][3]), 0.005);
}

TEST(PickPlaceSkill, MalformedInputOnAMoveHoldsThenFails) {
  SkillConfig c = test_config();
  c.max_lost_frames = 3;
  PickPlaceSkill skill(c, test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  SkillObservation obs = cell.observe();
  obs.e_J_e[0][0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(skill.tick(obs, Phase::kLift).status, SkillStatus::kHolding);
  EXPECT_EQ(skill.tick(obs, Phase::kLift).status, SkillStatus::kHolding);
  const SkillCommand cmd = skill.tick(obs, Phase::kLift);
  EXPECT_EQ(cmd.status, SkillStatus::kFailed);
  EXPECT_EQ(cmd.failure, SkillFailure::kInvalidInput);
  EXPECT_TRUE(internal::all_finite(cmd.qdot));
}

TEST(PickPlaceSkill, StraightMovesGoTheirDistance) {
  // Lift from the start pose: the TCP rises lift_height, orientation kept.
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  Cell cell = standard_cell();
  const vpHomogeneousMatrix w_M_g0 = cell.w_M_e * kEMg;
  SkillCommand cmd;
  int k = 0;
  do {
    cmd = skill.tick(cell.observe(), Phase::kLift);
    cell.step(cmd);
  } while (cmd.status != SkillStatus::kPhaseDone && ++k < 500);
  ASSERT_EQ(cmd.status, SkillStatus::kPhaseDone);
  const vpHomogeneousMatrix w_M_g1 = cell.w_M_e * kEMg;
  EXPECT_NEAR(w_M_g1[2][3] - w_M_g0[2][3], test_config().lift_height, 0.003);
  EXPECT_NEAR(w_M_g1[0][3], w_M_g0[0][3], 1e-3);
  EXPECT_NEAR(w_M_g1[1][3], w_M_g0[1][3], 1e-3);
  EXPECT_LT(angle_of(w_M_g0.inverse() * w_M_g1), vpMath::rad(0.2));
}

TEST(PickPlaceSkill, DesiredPosePutsTheTcpAboveTheTag) {
  PickPlaceSkill skill(test_config(), test_camera(), kEMc, kEMg);
  // camera at cd_M_t^-1 in the tag frame; TCP = that * c_M_g
  const vpHomogeneousMatrix t_M_g = skill.desired_tag_pose(0.1).inverse() * kEMc.inverse() * kEMg;
  EXPECT_NEAR(t_M_g[0][3], 0, 1e-12);
  EXPECT_NEAR(t_M_g[1][3], 0, 1e-12);
  EXPECT_NEAR(t_M_g[2][3], 0.1, 1e-12);
  EXPECT_NEAR(t_M_g[2][2], -1, 1e-12);  // approach axis into the tag
}

// approach_gain_scale speeds up the servo on the object's tag alone: approach and pre-grasp
// end sooner, within the same limits (run_episode checks every command), and the bin servo of
// transport keeps the configured gains.
TEST(PickPlaceSkill, ApproachGainScaleSpeedsUpTheObjectServoAlone) {
  SkillConfig fast_config = test_config();
  fast_config.approach_gain_scale = 2.0;
  PickPlaceSkill usual(test_config(), test_camera(), kEMc, kEMg);
  PickPlaceSkill fast(fast_config, test_camera(), kEMc, kEMg);
  EXPECT_DOUBLE_EQ(fast.servo().config().gain_at_zero, 2 * test_config().servo.gain_at_zero);
  EXPECT_DOUBLE_EQ(fast.servo().config().gain_at_infinity, 2 * test_config().servo.gain_at_infinity);
  EXPECT_DOUBLE_EQ(fast.servo().config().gain_slope_at_zero, 2 * test_config().servo.gain_slope_at_zero);
  EXPECT_DOUBLE_EQ(fast.bin_servo().config().gain_at_zero, test_config().servo.gain_at_zero);
  EXPECT_DOUBLE_EQ(fast.bin_servo().config().gain_at_infinity, test_config().servo.gain_at_infinity);
  Cell a = standard_cell(), b = standard_cell();
  const Episode slow_ep = run_episode(usual, a);
  const Episode fast_ep = run_episode(fast, b);
  ASSERT_FALSE(slow_ep.failed);
  ASSERT_FALSE(fast_ep.failed) << phase_name(fast_ep.last.phase) << " " << failure_name(fast_ep.last.failure);
  ASSERT_EQ(fast_ep.done.size(), kPhaseCount);
  const auto pre_grasp = static_cast<std::size_t>(Phase::kPreGrasp);
  EXPECT_LT(fast_ep.done_at[pre_grasp], 0.8 * slow_ep.done_at[pre_grasp]);
  const double dx = b.w_M_o[0][3] - b.w_M_k[0][3], dy = b.w_M_o[1][3] - b.w_M_k[1][3];
  EXPECT_LT(std::hypot(dx, dy), 0.01);  // placed as well
}

TEST(SkillConfig, ViolationsNameTheField) {
  EXPECT_NO_THROW(validate(SkillConfig{}));
  SkillConfig c;
  c.grasp_height = 0.2;
  EXPECT_THAT([&] { validate(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "SkillConfig::grasp_height = 0.2. Violated constraint: grasp_height < pre_grasp_height")));
  c = SkillConfig{};
  c.phase_timeout[3] = 0;
  EXPECT_THAT([&] { validate(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "SkillConfig::phase_timeout[grasp] = 0. Violated constraint: phase_timeout[grasp] > 0")));
  c = SkillConfig{};
  c.servo.period = -1;
  EXPECT_THAT([&] { validate(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("ServoConfig::period = -1")));
  c = SkillConfig{};
  c.approach_gain_scale = 0;
  EXPECT_THAT([&] { validate(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "SkillConfig::approach_gain_scale = 0. Violated constraint: approach_gain_scale > 0")));
  c = SkillConfig{};
  c.max_lost_frames = 0;
  EXPECT_THROW(PickPlaceSkill(c, test_camera(), kEMc, kEMg), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::control
