// MujocoCell: sim::World's joint controller and grasp rules (sim/src/world.cpp) on a MuJoCo
// model of the same cell.
#include "mujoco_cell.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>

namespace vbc::bench {

namespace {

// R^T v for MuJoCo's row-major 3x3 matrices.
std::array<double, 3> rot_t(const double* R, const double* v) {
  return {R[0] * v[0] + R[3] * v[1] + R[6] * v[2], R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
          R[2] * v[0] + R[5] * v[1] + R[8] * v[2]};
}

// Pose of body b in the frame of body a: position and row-major rotation.
void relative_pose(const mjData& d, int a, int b, double p[3], double R[9]) {
  const double* Ra = d.xmat + 9 * a;
  const double* Rb = d.xmat + 9 * b;
  const double dp[3] = {d.xpos[3 * b] - d.xpos[3 * a], d.xpos[3 * b + 1] - d.xpos[3 * a + 1],
                        d.xpos[3 * b + 2] - d.xpos[3 * a + 2]};
  const std::array<double, 3> r = rot_t(Ra, dp);
  std::copy(r.begin(), r.end(), p);
  mju_mulMatTMat(R, Ra, Rb, 3, 3, 3);
}

// sim/src/world.cpp within_grasp: the object centre between the pads.
bool within_grasp(const sim::ObjectConfig& o, const double p[3], const double R_TO[9],
                  const sim::GraspConfig& g) {
  if (std::abs(p[2]) > g.max_depth_offset) return false;
  double axis[3] = {0, 0, 0}, along_max = g.max_center_offset;
  if (o.shape == sim::ObjectShape::kPen) {  // the object's x in the TCP frame
    axis[0] = R_TO[0], axis[1] = R_TO[3], axis[2] = R_TO[6];
    along_max = std::max(along_max, 0.5 * o.size[0] - g.end_margin);
  }
  const double along = mju_dot3(p, axis);
  const double across[3] = {p[0] - along * axis[0], p[1] - along * axis[1], p[2] - along * axis[2]};
  return std::abs(along) <= along_max && std::abs(across[0]) <= g.max_center_offset &&
         std::abs(across[1]) <= g.max_center_offset;
}

}  // namespace

MujocoCell::MujocoCell(const sim::SimConfig& cell, const MujocoOptions& options) : cell_(cell) {
  model_ = load_mjcf(make_mjcf(cell_, convert_urdf(cell_.arm.urdf_path), options));
  data_ = mj_makeData(model_);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(cell_.arm.urdf_path);
  const auto joint = [&](const std::string& name) {
    const int j = mj_name2id(model_, mjOBJ_JOINT, name.c_str());
    const urdf::JointConstSharedPtr u = urdf->getJoint(name);
    if (j < 0 || !u || !u->limits) throw std::runtime_error("MujocoCell: no joint " + name);
    Joint out;
    out.dof = model_->jnt_dofadr[j];
    out.qpos = model_->jnt_qposadr[j];
    out.lower = u->limits->lower;
    out.upper = u->limits->upper;
    out.effort = u->limits->effort > 0 ? u->limits->effort : 1e3;  // as World
    return out;
  };

  // Arm joints: those on the path from the root to the flange, root first (as World).
  const int flange = mj_name2id(model_, mjOBJ_BODY, cell_.arm.flange_link.c_str());
  tcp_body_ = mj_name2id(model_, mjOBJ_BODY, cell_.arm.tcp_link.c_str());
  if (flange < 0 || tcp_body_ < 0) throw std::runtime_error("MujocoCell: no flange or tcp body");
  std::vector<std::string> names;
  for (int b = flange; b > 0; b = model_->body_parentid[b]) {
    for (int j = model_->body_jntadr[b] + model_->body_jntnum[b] - 1; j >= model_->body_jntadr[b];
         --j) {
      if (j >= 0) names.insert(names.begin(), mj_id2name(model_, mjOBJ_JOINT, j));
    }
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    Joint j = joint(names[i]);
    j.kp = cell_.arm.kp.at(i);
    j.kd = cell_.arm.kd.at(i);
    arm_.push_back(j);
  }
  finger_ = joint(cell_.arm.gripper_joint);
  finger_.kp = cell_.arm.gripper_kp;
  finger_.kd = cell_.arm.gripper_kd;
  finger_speed_ = urdf->getJoint(cell_.arm.gripper_joint)->limits->velocity;
  for (int b = 1; b < model_->nbody; ++b) {
    if (model_->body_rootid[b] == model_->body_rootid[tcp_body_]) arm_bodies_.push_back(b);
  }
  for (std::size_t i = 0; i < cell_.objects.size(); ++i) {
    const std::string n = std::to_string(i);
    object_bodies_.push_back(mj_name2id(model_, mjOBJ_BODY, ("object_" + n).c_str()));
    welds_.push_back(mj_name2id(model_, mjOBJ_EQUALITY, ("grasp_" + n).c_str()));
  }

  // Initial state as World's: arm at q_initial at rest, gripper as configured (mimic joints
  // follow), objects at their poses (the free joints' qpos0).
  for (std::size_t i = 0; i < arm_.size() && i < cell_.arm.q_initial.size(); ++i) {
    data_->qpos[arm_[i].qpos] = cell_.arm.q_initial[i];
  }
  const double f0 = std::clamp(cell_.arm.initial_gripper_opening / 2, finger_.lower, finger_.upper);
  data_->qpos[finger_.qpos] = f0;
  for (const auto& [name, u] : urdf->joints_) {
    if (u->mimic && u->mimic->joint_name == cell_.arm.gripper_joint) {
      data_->qpos[joint(name).qpos] = u->mimic->multiplier * f0 + u->mimic->offset;
    }
  }
  mj_forward(model_, data_);
  for (const Joint& j : arm_) q_ref_.push_back(data_->qpos[j.qpos]);
  qdot_des_.assign(arm_.size(), 0.0);
  finger_from_ = finger_target_ = f0;
  gripper_cmd_ = 2 * f0;
  gravity_comp_.assign(model_->nv, 0.0);
}

MujocoCell::~MujocoCell() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

double MujocoCell::finger_des(double t) const {
  const double step = finger_speed_ * std::max(0.0, t - t_ref_);
  return finger_from_ + std::clamp(finger_target_ - finger_from_, -step, step);
}

void MujocoCell::command(const std::vector<double>& qdot, double opening) {
  const double t = data_->time;
  for (std::size_t i = 0; i < arm_.size(); ++i) {
    q_ref_[i] = std::clamp(q_ref_[i] + qdot_des_[i] * (t - t_ref_), arm_[i].lower, arm_[i].upper);
    qdot_des_[i] = qdot.at(i);
  }
  finger_from_ = finger_des(t);
  t_ref_ = t;
  gripper_cmd_ = std::clamp(opening, 0.0, 2 * finger_.upper);
  // Pads rest on the held object instead of closing through it (as World).
  finger_target_ =
      grasped_ >= 0 ? std::max(gripper_cmd_, width_across(grasped_)) / 2 : gripper_cmd_ / 2;
}

void MujocoCell::control() {
  // World's JointController: tau = Kp (q_des - q) + Kd (qdot_des - qdot) + g(q), clamped.
  const mjModel* m = model_;
  mjData* d = data_;
  const double t = d->time;
  std::fill(gravity_comp_.begin(), gravity_comp_.end(), 0.0);
  const double zero[3] = {0, 0, 0};
  for (int b : arm_bodies_) {
    const double up[3] = {0, 0, m->body_mass[b] * cell_.gravity};
    mj_applyFT(m, d, up, zero, d->xipos + 3 * b, b, gravity_comp_.data());
  }
  if (grasped_ >= 0) {  // the payload's weight, as if carried by the TCP's body
    const int o = object_bodies_[grasped_];
    const double up[3] = {0, 0, m->body_mass[o] * cell_.gravity};
    mj_applyFT(m, d, up, zero, d->xipos + 3 * o, tcp_body_, gravity_comp_.data());
  }
  mju_zero(d->qfrc_applied, m->nv);
  for (std::size_t i = 0; i < arm_.size(); ++i) {
    const Joint& j = arm_[i];
    const double qd = std::clamp(q_ref_[i] + qdot_des_[i] * (t - t_ref_), j.lower, j.upper);
    const bool at_limit = qd <= j.lower || qd >= j.upper;
    const double ud = at_limit ? 0.0 : qdot_des_[i];
    const double tau =
        j.kp * (qd - d->qpos[j.qpos]) + j.kd * (ud - d->qvel[j.dof]) + gravity_comp_[j.dof];
    d->qfrc_applied[j.dof] = std::clamp(tau, -j.effort, j.effort);
  }
  const double qd = std::clamp(finger_des(t), finger_.lower, finger_.upper);
  const double f = finger_.kp * (qd - d->qpos[finger_.qpos]) - finger_.kd * d->qvel[finger_.dof] +
                   gravity_comp_[finger_.dof];
  d->qfrc_applied[finger_.dof] = std::clamp(f, -finger_.effort, finger_.effort);
}

void MujocoCell::step(double dt) {
  const double t_end = data_->time + dt;
  const double h = model_->opt.timestep;
  while (data_->time < t_end - 0.5 * h) {
    mj_step1(model_, data_);  // positions and velocities: what the controller reads
    control();
    mj_step2(model_, data_);
    ++steps_;
  }
  update_grasp();
}

std::array<double, 3> MujocoCell::tcp_position() const {
  const double* p = data_->xpos + 3 * tcp_body_;  // step() ends with mj_kinematics
  return {p[0], p[1], p[2]};
}

std::vector<double> MujocoCell::arm_q() const {
  std::vector<double> q;
  for (const Joint& j : arm_) q.push_back(data_->qpos[j.qpos]);
  return q;
}

std::array<double, 3> MujocoCell::object_position(std::size_t i) const {
  // qpos, not xpos: after mj_step2 the kinematics are those of the step's start
  const int adr = model_->jnt_qposadr[model_->body_jntadr[object_bodies_.at(i)]];
  return {data_->qpos[adr], data_->qpos[adr + 1], data_->qpos[adr + 2]};
}

double MujocoCell::width_across(std::size_t i) const {
  // World's width_across: the object's extent along the pad normal (TCP x).
  double p[3], R[9];
  relative_pose(*data_, tcp_body_, object_bodies_[i], p, R);
  const sim::ObjectConfig& o = cell_.objects[i];
  const double c[3] = {std::abs(R[0]), std::abs(R[1]), std::abs(R[2])};  // TCP x in O
  const auto round = [](double len, double diameter, double cos) {
    return len * cos + diameter * std::sqrt(std::max(0.0, 1 - cos * cos));
  };
  switch (o.shape) {
    case sim::ObjectShape::kBox:
      return o.size[0] * c[0] + o.size[1] * c[1] + o.size[2] * c[2];
    case sim::ObjectShape::kCylinder:
      return round(o.size[2], o.size[0], c[2]);
    case sim::ObjectShape::kSphere:
      return o.size[0];
    case sim::ObjectShape::kPen:
      return round(o.size[0], o.size[1], c[0]);
  }
  return 0;
}

void MujocoCell::update_grasp() {
  mj_kinematics(model_, data_);  // poses of the state reached
  const double opening = 2 * data_->qpos[finger_.qpos];
  if (grasped_ >= 0) {
    if (gripper_cmd_ > width_across(grasped_) + cell_.grasp.release_margin) {
      model_->eq_active[welds_[grasped_]] = 0;
      grasped_ = -1;
      command(qdot_des_, gripper_cmd_);
    }
    return;
  }
  for (std::size_t i = 0; i < object_bodies_.size(); ++i) {
    double p[3], R[9];
    relative_pose(*data_, tcp_body_, object_bodies_[i], p, R);
    const double w = width_across(i);
    if (gripper_cmd_ < w && within_grasp(cell_.objects[i], p, R, cell_.grasp) &&
        opening <= w + cell_.grasp.close_tolerance) {
      // Weld at the relative pose of this instant (no snap), as World's strategy C.
      double* data = model_->eq_data + mjNEQDATA * welds_[i];
      mju_copy3(data + 3, p);
      mju_mat2Quat(data + 6, R);
      model_->eq_active[welds_[i]] = 1;
      grasped_ = int(i);
      command(qdot_des_, gripper_cmd_);
      return;
    }
  }
}

}  // namespace vbc::bench
