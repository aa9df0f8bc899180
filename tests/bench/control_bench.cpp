// Time per tick of the servo law: VisualServo::tick (features, vpServo law, damped inverse of
// the arm part, joint-limit task, limits, convergence check) side by side with the bare ViSP
// law it wraps (vpServo EYEINHAND_L_cVe_eJe on the same features: buildFrom + set_cVe/eJe +
// computeControlLaw(t)). Same measurement, same 6-dof Jacobian. Target: < 50 us per tick.

#include <array>

#include <benchmark/benchmark.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/core/vpPoint.h>
#include <visp3/core/vpVelocityTwistMatrix.h>

#include "vbc/control/pick_place_skill.hpp"
#include "vbc/control/visual_servo.hpp"

namespace {

using namespace vbc::control;

constexpr double kTag = 0.05;
const vpHomogeneousMatrix kDesired(0, 0, 0.3, M_PI, 0, 0);
const vpHomogeneousMatrix kCurrent =
    vpHomogeneousMatrix(0.04, -0.03, 0.05, 0.15, -0.1, 0.4).inverse() * kDesired;
const vpHomogeneousMatrix kEMc(0.0, -0.06, 0.03, -0.2, 0.0, 0.0);

vpCameraParameters camera() {
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(600, 600, 320, 240);
  return cam;
}

std::array<vpPoint, 4> corners() {
  const double h = kTag / 2;
  return {vpPoint(-h, -h, 0), vpPoint(h, -h, 0), vpPoint(h, h, 0), vpPoint(-h, h, 0)};
}

vpMatrix arm_jacobian() {  // a well-conditioned 6x6 flange Jacobian (UR-like magnitudes)
  vpMatrix J(6, 6);
  const double v[6][6] = {{0.0, -0.3, -0.1, 0.05, 0.0, 0.0}, {0.4, 0.0, 0.0, 0.0, 0.08, 0.0},
                          {0.0, 0.35, 0.25, 0.1, 0.0, 0.0},  {0.0, 1.0, 1.0, 1.0, 0.0, 0.0},
                          {0.1, 0.0, 0.0, 0.0, 1.0, 0.2},    {1.0, 0.0, 0.0, 0.0, 0.1, 1.0}};
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j) J[i][j] = v[i][j];
  return J;
}

ServoInput input() {
  ServoInput in;
  in.c_M_t = kCurrent;
  auto pts = corners();
  for (std::size_t i = 0; i < 4; ++i) {
    pts[i].track(kCurrent);
    vpMeterPixelConversion::convertPoint(camera(), pts[i].get_x(), pts[i].get_y(), in.corners_px[i]);
  }
  in.e_J_e = arm_jacobian();
  return in;
}

void BM_VispServoLaw_Ibvs(benchmark::State& state) {
  const vpCameraParameters cam = camera();
  const ServoInput in = input();
  std::array<vpFeaturePoint, 4> s, sd;
  vpServo task;
  task.setServo(vpServo::EYEINHAND_L_cVe_eJe);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(vpAdaptiveGain(1.5, 0.4, 30));
  auto pts = corners();
  for (std::size_t i = 0; i < 4; ++i) {
    vpPoint p = pts[i];
    p.track(kDesired);
    sd[i].buildFrom(p.get_x(), p.get_y(), p.get_Z());
    task.addFeature(s[i], sd[i]);
  }
  const vpVelocityTwistMatrix c_V_e(kEMc.inverse());
  double t = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < 4; ++i) {
      double x = 0, y = 0;
      vpPixelMeterConversion::convertPoint(cam, in.corners_px[i], x, y);
      vpPoint p = pts[i];
      p.track(in.c_M_t);
      s[i].buildFrom(x, y, p.get_Z());
    }
    task.set_cVe(c_V_e);
    task.set_eJe(in.e_J_e);
    benchmark::DoNotOptimize(task.computeControlLaw(t));
    t += 0.04;
  }
}
BENCHMARK(BM_VispServoLaw_Ibvs);

void BM_VisualServo_Ibvs(benchmark::State& state) {
  ServoConfig c;
  c.tag_size = kTag;
  VisualServo servo(c, camera(), kEMc);
  servo.set_target(kDesired);
  const ServoInput in = input();
  for (auto _ : state) benchmark::DoNotOptimize(servo.tick(in));
}
BENCHMARK(BM_VisualServo_Ibvs);

void BM_VisualServo_IbvsJointLimits(benchmark::State& state) {
  ServoConfig c;
  c.tag_size = kTag;
  VisualServo servo(c, camera(), kEMc);
  servo.set_target(kDesired);
  ServoInput in = input();
  in.q.resize(6);
  in.q_min.resize(6);
  in.q_max.resize(6);
  for (unsigned int i = 0; i < 6; ++i) {
    in.q[i] = 0.9;  // inside the avoidance zone of [-1, 1]: the secondary task works
    in.q_min[i] = -1;
    in.q_max[i] = 1;
  }
  for (auto _ : state) benchmark::DoNotOptimize(servo.tick(in));
}
BENCHMARK(BM_VisualServo_IbvsJointLimits);

void BM_VispServoLaw_Pbvs(benchmark::State& state) {
  vpFeatureTranslation s_t(vpFeatureTranslation::cdMc), sd_t(vpFeatureTranslation::cdMc);
  vpFeatureThetaU s_tu(vpFeatureThetaU::cdRc), sd_tu(vpFeatureThetaU::cdRc);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_L_cVe_eJe);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(vpAdaptiveGain(1.5, 0.4, 30));
  task.addFeature(s_t, sd_t);
  task.addFeature(s_tu, sd_tu);
  const vpVelocityTwistMatrix c_V_e(kEMc.inverse());
  const vpMatrix J = arm_jacobian();
  double t = 0;
  for (auto _ : state) {
    const vpHomogeneousMatrix cd_M_c = kDesired * kCurrent.inverse();
    s_t.buildFrom(cd_M_c);
    s_tu.buildFrom(cd_M_c);
    task.set_cVe(c_V_e);
    task.set_eJe(J);
    benchmark::DoNotOptimize(task.computeControlLaw(t));
    t += 0.04;
  }
}
BENCHMARK(BM_VispServoLaw_Pbvs);

void BM_VisualServo_Pbvs(benchmark::State& state) {
  ServoConfig c;
  c.tag_size = kTag;
  c.scheme = ServoScheme::kPbvs;
  VisualServo servo(c, camera(), kEMc);
  servo.set_target(kDesired);
  const ServoInput in = input();
  for (auto _ : state) benchmark::DoNotOptimize(servo.tick(in));
}
BENCHMARK(BM_VisualServo_Pbvs);

void BM_PickPlaceSkill_PreGraspTick(benchmark::State& state) {
  SkillConfig c;
  c.servo.tag_size = kTag;
  c.phase_timeout.fill(1e9);
  PickPlaceSkill skill(c, camera(), kEMc, vpHomogeneousMatrix(0, 0, 0.15, 0, 0, 0));
  const ServoInput in = input();
  SkillObservation obs;
  obs.target.visible = true;
  obs.target.corners_px = in.corners_px;
  obs.target.c_M_t = in.c_M_t;
  obs.e_J_e = in.e_J_e;
  for (auto _ : state) benchmark::DoNotOptimize(skill.tick(obs, Phase::kPreGrasp));
}
BENCHMARK(BM_PickPlaceSkill_PreGraspTick);

}  // namespace

BENCHMARK_MAIN();
