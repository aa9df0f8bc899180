// Physics peer (issue 13): vbc's Simbody World beside MuJoCo 2.2 on the same cell, in one run.
// The sort3 scene (seed 0) with its objects awake (no sleeping: MuJoCo 2.2 has none), the arm
// holding its start pose under World's joint controller; one 1/30 s step per iteration.
// Cost = CPU time per simulated second (Simbody's steps are error-controlled, MuJoCo's fixed:
// compare what a simulated second costs, with each engine's accuracy settings beside it).
// Then a scripted grasp in both engines: the same joint trajectory down to the red box, close,
// weld (World's rule, at the relative pose of that instant), lift; the held object's
// trajectory difference between the engines.

#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpThetaUVector.h>

#include "mujoco_cell.hpp"
#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/io/scene_sampling.hpp"
#include "vbc/sim/world.hpp"

namespace {

using namespace vbc;

constexpr double kFrame = 1.0 / 30;
constexpr double kTarget = 3.0;  // issue 13: Simbody within 3x of MuJoCo's cost

// sort3, seed 0, objects awake.
sim::SimConfig awake_cell() {
  static const app::Scenario s =
      app::load_scenario(std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml");
  sim::SimConfig cfg = app::sample_episode(s, 0);
  cfg.sleep_resting_objects = false;
  return cfg;
}

// Arguments: MuJoCo's steps per second; for the grasp, then 1 for a stiff weld (as hard as
// MuJoCo allows at that timestep: time constant 2 dt, impedance 0.99 to 0.999), 0 for the default.
bench::MujocoOptions mujoco_options(benchmark::State& state, bool grasp = false) {
  bench::MujocoOptions o;
  o.timestep = 1.0 / double(state.range(0));
  if (grasp && state.range(1)) {
    o.weld_solref = {2 * o.timestep, 1.0};
    o.weld_solimp = {0.99, 0.999, 0.001, 0.5, 2};
  }
  return o;
}

std::string simbody_label(const sim::SimConfig& c) {
  char s[160];
  std::snprintf(s, sizeof s, "Simbody RKMerson accuracy %g, contact %g Pa, dissipation %g s/m",
                c.integrator_accuracy, c.contact_stiffness, c.contact_dissipation);
  return s;
}

std::string mujoco_label(const bench::MujocoOptions& o, bool weld = false) {
  char s[240];
  int n = std::snprintf(s, sizeof s, "MuJoCo %s dt %g s, solref %g %g, solimp %g %g %g %g %g",
                        o.integrator.c_str(), o.timestep, o.solref[0], o.solref[1], o.solimp[0],
                        o.solimp[1], o.solimp[2], o.solimp[3], o.solimp[4]);
  if (weld) {
    std::snprintf(s + n, sizeof s - n, "; weld solref %g %g, solimp %g %g", o.weld_solref[0],
                  o.weld_solref[1], o.weld_solimp[0], o.weld_solimp[1]);
  }
  return s;
}

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// The arm holds its pose: zero speeds, gripper open (as bench_sim's physics rows).
void hold(sim::World& w) { w.arm().command(vpColVector(6, 0.0), 0.08); }
void hold(bench::MujocoCell& m) { m.command(std::vector<double>(6, 0.0), 0.08); }

void BM_Simbody_HoldAwake(benchmark::State& state) {
  const sim::SimConfig cfg = awake_cell();
  sim::World world(cfg);
  hold(world);
  world.step(0.5);  // settle before timing, as bench_sim
  const long long steps0 = world.integrator_steps();
  for (auto _ : state) world.step(kFrame);
  const double sim_s = double(state.iterations()) * kFrame;
  state.counters["sim_s_per_cpu_s"] =
      benchmark::Counter(kFrame, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["steps_per_sim_s"] = double(world.integrator_steps() - steps0) / sim_s;
  state.SetLabel(simbody_label(cfg));
}

void BM_MuJoCo_HoldAwake(benchmark::State& state) {
  const bench::MujocoOptions opt = mujoco_options(state);
  bench::MujocoCell cell(awake_cell(), opt);
  hold(cell);
  cell.step(0.5);
  for (auto _ : state) cell.step(kFrame);
  state.counters["sim_s_per_cpu_s"] =
      benchmark::Counter(kFrame, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["contacts"] = cell.contacts();
  state.SetLabel(mujoco_label(opt));
}

// Both engines stepped in turn in each iteration, each timed by its own thread CPU time: the
// ratio then compares them under the same machine load.
void run_side_by_side(benchmark::State& state, bool simbody_asleep) {
  const bench::MujocoOptions opt = mujoco_options(state);
  sim::SimConfig simbody_cell = awake_cell();
  simbody_cell.sleep_resting_objects = simbody_asleep;
  sim::World world(simbody_cell);
  bench::MujocoCell cell(awake_cell(), opt);
  hold(world);
  hold(cell);
  world.step(0.5);
  cell.step(0.5);
  double simbody_cpu = 0, mujoco_cpu = 0;
  for (auto _ : state) {
    const double t0 = thread_cpu_s();
    world.step(kFrame);
    const double t1 = thread_cpu_s();
    cell.step(kFrame);
    mujoco_cpu += thread_cpu_s() - t1;
    simbody_cpu += t1 - t0;
  }
  const double sim_s = double(state.iterations()) * kFrame;
  const double ratio = simbody_cpu / mujoco_cpu;
  state.counters["simbody_cpu_s_per_sim_s"] = simbody_cpu / sim_s;
  state.counters["mujoco_cpu_s_per_sim_s"] = mujoco_cpu / sim_s;
  state.counters["ratio_simbody_over_mujoco"] = ratio;
  state.counters["within_3x"] = ratio <= kTarget ? 1 : 0;
  state.SetLabel(mujoco_label(opt));
}

void BM_SideBySide_HoldAwake(benchmark::State& s) { run_side_by_side(s, false); }
// Reference, not issue 13's measure: vbc as it runs by default, resting objects asleep
// (locked), against MuJoCo 2.2 with its objects awake (it has no sleeping).
void BM_SideBySide_SimbodyAsleep(benchmark::State& s) { run_side_by_side(s, true); }

// ---------------------------------------------------------------------------------------------
// Scripted grasp

// Damped least squares on the TCP pose with World's kinematics (teleporting a scratch world).
vpColVector solve_ik(sim::World& w, vpColVector q, const vpHomogeneousMatrix& w_M_target) {
  for (int it = 0; it < 200; ++it) {
    w.set_arm_configuration(q);
    const vpHomogeneousMatrix w_M_t = w.w_M_tcp(), w_M_e = w.w_M_e();
    const vpRotationMatrix R_we = w_M_e.getRotationMatrix();
    const vpThetaUVector tu(w_M_target.getRotationMatrix() * w_M_t.getRotationMatrix().t());
    vpColVector err(6);
    for (unsigned k = 0; k < 3; ++k) {
      err[k] = w_M_target[k][3] - w_M_t[k][3];
      err[k + 3] = tu[k];
    }
    if (err.frobeniusNorm() < 1e-9) return q;
    const vpMatrix eJe = w.arm().e_J_e();
    const double r[3] = {w_M_t[0][3] - w_M_e[0][3], w_M_t[1][3] - w_M_e[1][3],
                         w_M_t[2][3] - w_M_e[2][3]};
    vpMatrix J(6, eJe.getCols());
    for (unsigned j = 0; j < eJe.getCols(); ++j) {
      double v[3], om[3];
      for (unsigned a = 0; a < 3; ++a) {
        v[a] = om[a] = 0;
        for (unsigned b = 0; b < 3; ++b) {
          v[a] += R_we[a][b] * eJe[b][j];
          om[a] += R_we[a][b] * eJe[b + 3][j];
        }
      }
      const double vt[3] = {v[0] + om[1] * r[2] - om[2] * r[1], v[1] + om[2] * r[0] - om[0] * r[2],
                            v[2] + om[0] * r[1] - om[1] * r[0]};  // v + w x r
      for (unsigned a = 0; a < 3; ++a) {
        J[a][j] = vt[a];
        J[a + 3][j] = om[a];
      }
    }
    vpMatrix JJt = J * J.t();
    for (unsigned k = 0; k < 6; ++k) JJt[k][k] += 1e-6;
    q += J.t() * (JJt.inverseByLU() * err);
  }
  throw std::runtime_error("solve_ik: no convergence");
}

struct Segment {
  double duration;   // [s]
  vpColVector goal;  // joint waypoint reached at its end
  double opening;    // gripper command [m]
};

constexpr std::size_t kHeld = 0;  // sort3's red box

// Settle, above the box, down to it, close, lift 0.2 m, hold: joint waypoints by IK with the
// TCP orientation of the start pose.
std::vector<Segment> grasp_script(const sim::SimConfig& cfg) {
  sim::World scratch(cfg);
  const vpColVector q0(cfg.arm.q_initial);
  const vpHomogeneousMatrix w_M_t0 = scratch.w_M_tcp();
  const vpHomogeneousMatrix w_M_o = cfg.objects[kHeld].w_M_o;
  const auto at = [&](double z) {
    vpHomogeneousMatrix M = w_M_t0;
    M[0][3] = w_M_o[0][3], M[1][3] = w_M_o[1][3], M[2][3] = z;
    return M;
  };
  const double zc = w_M_o[2][3];
  const vpColVector q_above = solve_ik(scratch, q0, at(zc + 0.08));
  const vpColVector q_grasp = solve_ik(scratch, q_above, at(zc));
  const vpColVector q_lift = solve_ik(scratch, q_grasp, at(zc + 0.2));
  return {{0.5, q0, 0.08},      {1.5, q_above, 0.08}, {1.0, q_grasp, 0.08},
          {0.5, q_grasp, 0.0},  {1.5, q_lift, 0.0},   {0.5, q_lift, 0.0}};
}

// World and MujocoCell under one driver.
struct SimbodyEngine {
  sim::World& w;
  void command(const vpColVector& qdot, double opening) { w.arm().command(qdot, opening); }
  void step(double dt) { w.step(dt); }
  vpTranslationVector held() const { return w.w_M_o(kHeld).getTranslationVector(); }
  vpTranslationVector tcp() const { return w.w_M_tcp().getTranslationVector(); }
  bool holding() const { return w.grasped_object() == int(kHeld); }
};
struct MujocoEngine {
  bench::MujocoCell& m;
  void command(const vpColVector& qdot, double opening) {
    m.command(std::vector<double>(qdot.data, qdot.data + qdot.size()), opening);
  }
  void step(double dt) { m.step(dt); }
  vpTranslationVector held() const {
    const std::array<double, 3> p = m.object_position(kHeld);
    return vpTranslationVector(p[0], p[1], p[2]);
  }
  vpTranslationVector tcp() const {
    const std::array<double, 3> p = m.tcp_position();
    return vpTranslationVector(p[0], p[1], p[2]);
  }
  bool holding() const { return m.grasped_object() == int(kHeld); }
};

struct Trace {
  std::vector<vpTranslationVector> held;  // object position after each 1/30 s tick
  std::vector<vpTranslationVector> tcp;   // TCP position after each tick
  std::vector<char> holding;
  double cpu_s = 0;
};

// Piecewise-linear joint set-point: each segment commands the constant speed that takes the
// previous waypoint to its goal in its duration (World integrates it exactly).
template <class Engine>
Trace play(Engine e, const std::vector<Segment>& script, const vpColVector& q0) {
  Trace tr;
  vpColVector from = q0;
  const double t0 = thread_cpu_s();
  for (const Segment& s : script) {
    e.command((s.goal - from) / s.duration, s.opening);
    const int ticks = int(std::lround(s.duration / kFrame));
    for (int k = 0; k < ticks; ++k) {
      e.step(kFrame);
      tr.held.push_back(e.held());
      tr.tcp.push_back(e.tcp());
      tr.holding.push_back(e.holding());
    }
    from = s.goal;
  }
  tr.cpu_s = thread_cpu_s() - t0;
  return tr;
}

double first_hold_time(const Trace& t) {
  const auto it = std::find(t.holding.begin(), t.holding.end(), 1);
  return it == t.holding.end() ? -1 : kFrame * double(1 + (it - t.holding.begin()));
}

void BM_ScriptedGrasp(benchmark::State& state) {
  const sim::SimConfig cfg = awake_cell();
  const bench::MujocoOptions opt = mujoco_options(state, true);
  const std::vector<Segment> script = grasp_script(cfg);
  Trace a, b;
  for (auto _ : state) {
    sim::World world(cfg);
    bench::MujocoCell cell(cfg, opt);
    a = play(SimbodyEngine{world}, script, vpColVector(cfg.arm.q_initial));
    b = play(MujocoEngine{cell}, script, vpColVector(cfg.arm.q_initial));
  }
  if (!a.holding.back() || !b.holding.back()) {
    state.SkipWithError("an engine does not hold the red box at the end of the script");
    return;
  }
  // Position differences between the engines, each 1/30 s: the held object over the whole
  // script, while both hold it, while it rests (neither holds it), and the TCP (how much of
  // the object's difference is the arm's).
  double max_all = 0, sq_all = 0, max_held = 0, sq_held = 0, max_rest = 0, max_tcp = 0;
  int n_held = 0;
  for (std::size_t k = 0; k < a.held.size(); ++k) {
    const double d = (a.held[k] - b.held[k]).frobeniusNorm();
    max_all = std::max(max_all, d);
    sq_all += d * d;
    max_tcp = std::max(max_tcp, (a.tcp[k] - b.tcp[k]).frobeniusNorm());
    if (a.holding[k] && b.holding[k]) {
      max_held = std::max(max_held, d);
      sq_held += d * d;
      ++n_held;
    } else if (!a.holding[k] && !b.holding[k]) {
      max_rest = std::max(max_rest, d);
    }
  }
  const double sim_s = kFrame * double(a.held.size());
  state.counters["held_max_diff_m"] = max_held;
  state.counters["held_rms_diff_m"] = std::sqrt(sq_held / std::max(1, n_held));
  state.counters["rest_max_diff_m"] = max_rest;
  state.counters["tcp_max_diff_m"] = max_tcp;
  state.counters["script_max_diff_m"] = max_all;
  state.counters["script_rms_diff_m"] = std::sqrt(sq_all / double(a.held.size()));
  state.counters["grasp_t_simbody_s"] = first_hold_time(a);
  state.counters["grasp_t_mujoco_s"] = first_hold_time(b);
  const double z0 = cfg.objects[kHeld].w_M_o[2][3];
  state.counters["lift_simbody_m"] = a.held.back()[2] - z0;
  state.counters["lift_mujoco_m"] = b.held.back()[2] - z0;
  state.counters["simbody_cpu_s_per_sim_s"] = a.cpu_s / sim_s;
  state.counters["mujoco_cpu_s_per_sim_s"] = b.cpu_s / sim_s;
  state.SetLabel(mujoco_label(opt, true));
}

}  // namespace

// MuJoCo's steps per second: 500 (its default timestep, 2 ms), 600 (1/600 s divides the 1/30 s
// tick, so both engines' commands and samples fall at the same instants) and 2400 (the grasp's
// convergence in dt).
BENCHMARK(BM_Simbody_HoldAwake)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MuJoCo_HoldAwake)->Arg(500)->Arg(600)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SideBySide_HoldAwake)->Arg(500)->Arg(600)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SideBySide_SimbodyAsleep)->Arg(500)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScriptedGrasp)
    ->Args({600, 0})
    ->Args({600, 1})
    ->Args({2400, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
