// sim: simulated seconds per wall second (physics alone; physics + rendering the scene camera
// at 640x480 every 1/30 s) and render time per frame, on the sort3 scene with its objects
// resting on the table. Side by side: resting objects asleep (the default) vs awake (the raw
// compliant contact), and MSAA 4x vs 1x (the default).

#include <benchmark/benchmark.h>

#include <memory>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/io/scene_sampling.hpp"
#include "vbc/sim/renderer.hpp"
#include "vbc/sim/world.hpp"

namespace {

using namespace vbc;

const app::Scenario& sort3() {
  static const app::Scenario s =
      app::load_scenario(std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml");
  return s;
}

constexpr double kFrame = 1.0 / 30;

// The arm holds its pose (zero command): what costs is the arm's control loop plus contact.
void run_physics(benchmark::State& state, bool sleep, bool render, int samples) {
  sim::SimConfig cfg = app::sample_episode(sort3(), 0);
  cfg.sleep_resting_objects = sleep;
  sim::World world(cfg);
  world.arm().command(vpColVector(6, 0.0), 0.08);
  world.step(0.5);  // settle (and fall asleep) before timing
  std::unique_ptr<sim::Renderer> renderer;
  sim::CameraView view = sort3().cameras[0].view;
  if (render) {
    sim::RenderConfig rc = sort3().render;
    rc.samples = samples;
    renderer = std::make_unique<sim::Renderer>(rc);
  }
  for (auto _ : state) {
    world.step(kFrame);
    if (renderer) benchmark::DoNotOptimize(renderer->render(world.visuals(), view).data);
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(kFrame, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Physics_ObjectsAsleep(benchmark::State& s) { run_physics(s, true, false, 4); }
void BM_Physics_ObjectsAwake(benchmark::State& s) { run_physics(s, false, false, 4); }
void BM_PhysicsAndRender640x480_ObjectsAsleep(benchmark::State& s) { run_physics(s, true, true, 4); }
void BM_PhysicsAndRender640x480_ObjectsAwake(benchmark::State& s) { run_physics(s, false, true, 4); }
void BM_PhysicsAndRender640x480_ObjectsAsleep_NoMSAA(benchmark::State& s) {
  run_physics(s, true, true, 1);
}

void run_render(benchmark::State& state, int samples) {
  sim::World world(app::sample_episode(sort3(), 0));
  sim::RenderConfig rc = sort3().render;
  rc.samples = samples;
  sim::Renderer renderer(rc);
  const sim::CameraView view = sort3().cameras[0].view;
  const std::vector<sim::Visual> visuals = world.visuals();
  renderer.render(visuals, view);  // first frame: shader and texture upload
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(visuals, view).data);
  state.counters["frames_per_s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Render640x480_MSAA4(benchmark::State& s) { run_render(s, 4); }
void BM_Render640x480_NoMSAA(benchmark::State& s) { run_render(s, 1); }

void BM_Visuals_Collect(benchmark::State& state) {
  sim::World world(app::sample_episode(sort3(), 0));
  for (auto _ : state) benchmark::DoNotOptimize(world.visuals().size());
}

}  // namespace

// Process CPU time: llvmpipe renders on its own threads, which a thread clock would miss. The
// rates (sim_s_per_wall_s, frames_per_s) are per second of that CPU time: on a loaded machine
// they estimate what an idle one gives; "Time" is the wall clock of the run.
BENCHMARK(BM_Physics_ObjectsAsleep)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_Physics_ObjectsAwake)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_PhysicsAndRender640x480_ObjectsAsleep)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_PhysicsAndRender640x480_ObjectsAwake)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_PhysicsAndRender640x480_ObjectsAsleep_NoMSAA)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_Render640x480_MSAA4)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_Render640x480_NoMSAA)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_Visuals_Collect)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

BENCHMARK_MAIN();
