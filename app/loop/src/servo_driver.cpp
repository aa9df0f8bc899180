#include "vbc/app/loop/servo_driver.hpp"

#include <algorithm>
#include <cmath>
#include <exception>


#include "vbc/perception/tag_family.hpp"
#include "vbc/perception/tag_pose.hpp"
#include "vbc/sim/tag_texture.hpp"

namespace vbc::app {

bool same_tag(const perception::TagDetection& d, const sim::TagConfig& t) {
  return d.id == t.id && d.family == perception::parse_tag_family(t.family);
}

std::vector<perception::TagFamily> scenario_tag_families(const sim::SimConfig& cell) {
  std::vector<perception::TagFamily> families;
  auto add = [&](const std::string& name) {
    const perception::TagFamily f = perception::parse_tag_family(name);
    if (std::find(families.begin(), families.end(), f) == families.end()) families.push_back(f);
  };
  for (const auto& o : cell.objects) add(o.tag.family);
  for (const auto& b : cell.bins) add(b.tag.family);
  return families;
}

std::vector<vpHomogeneousMatrix> bin_slots(const sim::BinConfig& bin, std::size_t count) {
  std::vector<vpHomogeneousMatrix> slots;
  const double pitch = bin.inner_size[1] / static_cast<double>(std::max<std::size_t>(count, 1));
  for (std::size_t j = 0; j < count; ++j) {
    const double y = (static_cast<double>(j) - 0.5 * static_cast<double>(count - 1)) * pitch;
    slots.emplace_back(0, y, 0, 0, 0, 0);
  }
  return slots;
}

double grasp_offset(const sim::ObjectConfig& o) {
  return o.shape == sim::ObjectShape::kPen ? 0.25 * o.size[0] : 0.0;
}

vpHomogeneousMatrix bin_tag_M_place(const sim::BinConfig& bin, const vpHomogeneousMatrix& k_M_slot) {
  vpHomogeneousMatrix tag_M_place = sim::bin_M_tag(bin).inverse() * k_M_slot;
  tag_M_place[2][3] = 0.0;
  return tag_M_place;
}

control::SkillTask pick_place_task(const sim::ObjectConfig& object, const sim::BinConfig& bin,
                                   const vpHomogeneousMatrix& k_M_slot) {
  control::SkillTask task;
  task.grasp_height = -sim::half_height(object);  // pads around the middle (class data)
  task.grasp_yaw = sim::grasp_yaw(object);         // across the narrow side (class data)
  task.grasp_offset = grasp_offset(object);
  task.place_height = sim::half_height(object) + 0.01;  // set down 1 cm above the bin floor
  // held with TCP x along the object's axis at grasp_yaw (0 or a quarter turn)
  const std::array<double, 3> e = sim::half_extents(object);
  const bool turned = std::fabs(std::sin(task.grasp_yaw)) > 0.5;
  task.held_half_extents = {turned ? e[1] : e[0], turned ? e[0] : e[1], e[2]};
  task.tag_M_place = bin_tag_M_place(bin, k_M_slot);
  return task;
}

ServoDriver::ServoDriver(control::SkillConfig config, const vpCameraParameters& wrist_cam,
                         const vpHomogeneousMatrix& e_M_c, const vpHomogeneousMatrix& e_M_tcp)
    : config_(std::move(config)), cam_(wrist_cam), e_M_c_(e_M_c), e_M_tcp_(e_M_tcp) {
  control::validate(config_);
}

ServoDriver::~ServoDriver() = default;

void ServoDriver::start(const sim::TagConfig& object_tag, const sim::TagConfig& bin_tag,
                        const control::SkillTask& task, double period_s) {
  control::SkillConfig sc = config_;
  sc.servo.period = period_s;
  sc.servo.tag_size = object_tag.size;
  sc.bin_tag_size = bin_tag.size;
  auto skill = std::make_unique<control::PickPlaceSkill>(sc, cam_, e_M_c_, e_M_tcp_);
  skill->set_task(task);
  skill_ = std::move(skill);
  object_tag_ = object_tag;
  bin_tag_ = bin_tag;
  blind_ = task.blind;
  previous_target_.reset();
  previous_bin_.reset();
}

void ServoDriver::continue_from(const vpColVector& qdot) {
  if (skill_) skill_->continue_from(qdot);
}

void ServoDriver::restart_phase() {
  if (skill_) skill_->reset();
}

control::SkillCommand ServoDriver::tick(const std::vector<perception::TagDetection>* wrist_tags,
                                        const sim::ArmInterface& arm,
                                        const std::optional<vpHomogeneousMatrix>& b_M_target,
                                        const std::optional<vpHomogeneousMatrix>& b_M_bin,
                                        control::Phase phase) {
  control::SkillCommand hold;
  hold.phase = phase;
  hold.status = control::SkillStatus::kHolding;
  hold.qdot = vpColVector(static_cast<unsigned int>(arm.dof()), 0.0);
  hold.gripper = config_.gripper_open;
  if (!skill_) return hold;
  try {
    control::SkillObservation so;
    if (wrist_tags != nullptr) {
      auto view = [&](const sim::TagConfig& tag, std::optional<vpHomogeneousMatrix>& previous,
                      control::TagView& out) {
        for (const perception::TagDetection& d : *wrist_tags) {
          if (!same_tag(d, tag)) continue;
          try {
            const perception::TagPose pose = perception::estimate_tag_pose(
                d.corners, cam_, tag.size, previous ? &*previous : nullptr);
            out.visible = true;
            out.corners_px = d.corners;
            out.c_M_t = pose.c_M_t;
            previous = pose.c_M_t;
          } catch (const std::exception&) {
          }
          return;
        }
        previous.reset();
      };
      if (!blind_) view(object_tag_, previous_target_, so.target);  // blind: its tag is not on top
      view(bin_tag_, previous_bin_, so.bin);
    }
    so.b_M_target = b_M_target;
    so.b_M_bin = b_M_bin;
    so.gripper_opening = arm.gripper_opening();
    so.holding = arm.holding();
    so.q = arm.q();
    so.qdot = arm.qdot();
    so.q_min = arm.limits().q_min;
    so.q_max = arm.limits().q_max;
    so.e_J_e = arm.e_J_e();
    so.b_M_e = arm.b_M_e();
    last_obs_ = so;
    return skill_->tick(so, phase);
  } catch (const std::exception&) {
    return hold;  // a malformed arm state: hold still (the skill itself never throws)
  }
}

}  // namespace vbc::app
