// `vbc run`: the pick-place app on a recorded demonstration video (perceive, classify, extract
// the task, execute it closed-loop in simulation), and `vbc run --replay` on a wrist-camera video.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/io/assets.hpp"
#include "vbc/app/io/calibration_io.hpp"
#include "vbc/app/io/camera_file.hpp"
#include "vbc/app/io/registry_file.hpp"
#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/io/scenario_registry.hpp"
#include "vbc/app/video/demo_analysis.hpp"
#include "vbc/app/video/demo_model.hpp"
#include "vbc/app/video/demo_scene.hpp"
#include "vbc/app/video/imitation.hpp"
#include "vbc/app/video/replay.hpp"
#include "vbc/app/video/task_extraction.hpp"
#include "vbc/control/phase.hpp"
#include "vbc/policy/policy_model.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;


struct RunCliOptions {
  std::string video, camera, scene;
  std::string scenario = asset_path("scenarios/sort3.yaml");
  std::string model;
  bool model_given = false;
  std::string out = "out/run";
  std::string json_path;
  bool no_execute = false;
  bool replay = false;
  std::string export_inputs;
  int threads = 2;        // tag detector threads on the demonstration video
  int rollout_every = 2;  // rollout.mp4 gets every this many control ticks
};

double round_to(double v, double step) { return std::round(v / step) * step; }
json time_or_null(double t) { return t < 0 ? json(nullptr) : json(round_to(t, 1e-3)); }

// The demo's class of an object: the model's majority vote, else the scene file's.
std::pair<std::string, std::string> object_class(const DemoObject& o, const DemoAnalysis& a) {
  if (!a.model_object_classes.empty()) {
    const auto best = std::max_element(o.class_votes.begin(), o.class_votes.end());
    if (best != o.class_votes.end() && *best > 0) {
      return {a.model_object_classes[std::size_t(best - o.class_votes.begin())], "model"};
    }
  }
  return {o.registry_class, "scene file"};
}

// Checks that the video shows the scene file's scene; throws otherwise.
void check_video_matches(const DemoAnalysis& a, const perception::SceneRegistry& registry,
                         const RunCliOptions& o) {
  if (a.frames_with_tags == 0) {
    throw std::invalid_argument("no AprilTag of the scene file's families in any of the " +
                                std::to_string(a.frames) + " frames of '" + o.video +
                                "': nothing to perceive (is it a demonstration video?)");
  }
  std::string unknown;
  for (const auto& t : a.unknown_tags) unknown += (unknown.empty() ? "" : ", ") + t;
  const bool any_object = std::any_of(a.objects.begin(), a.objects.end(),
                                      [](const DemoObject& d) { return d.frames_seen > 0; });
  if (!any_object) {
    throw std::invalid_argument("scene file '" + o.scene + "' disagrees with the video '" + o.video +
                                "': none of its objects appears" +
                                (unknown.empty() ? "" : "; the video shows tags it does not list: " + unknown));
  }
  if (a.frames_with_world == 0) {
    throw std::invalid_argument("scene file '" + o.scene + "' disagrees with the video '" + o.video +
                                "': its world tag " + std::string(perception::family_name(registry.world_tag->family)) +
                                ":" + std::to_string(registry.world_tag->id) + " never appears" +
                                (unknown.empty() ? "" : "; the video shows tags it does not list: " + unknown));
  }
}

json demo_json(const DemoAnalysis& a) {
  json objects = json::array();
  for (const DemoObject& d : a.objects) {
    const auto [cls, source] = object_class(d, a);
    json o = {{"object", d.name}, {"scene_name", d.registry_name}, {"frames_seen", d.frames_seen},
              {"class", cls}, {"class_source", source}};
    const std::size_t k = std::size_t(&d - a.objects.data());
    if (a.start.objects[k]) {
      const vpHomogeneousMatrix& M = *a.start.objects[k];
      o["start"] = {{"x", round_to(M[0][3], 1e-4)}, {"y", round_to(M[1][3], 1e-4)},
                    {"yaw", round_to(std::atan2(M[1][0], M[0][0]), 1e-4)}};
    } else {
      o["start"] = nullptr;
    }
    if (!a.model_object_classes.empty()) {
      json votes = json::object();
      for (std::size_t c = 0; c < d.class_votes.size(); ++c) votes[a.model_object_classes[c]] = d.class_votes[c];
      o["class_votes"] = votes;
      json phases = json::object();
      for (std::size_t p = 0; p < d.phase_first_s.size(); ++p) {
        phases[std::string(control::kPhaseNames[p])] = time_or_null(d.phase_first_s[p]);
      }
      o["model_phase_first_s"] = phases;
    }
    objects.push_back(o);
  }
  json order = json::array();
  for (std::size_t k : a.handling_order) order.push_back(a.objects[k].name);
  return {{"frames", a.frames}, {"fps", a.fps}, {"duration_s", round_to(a.duration_s, 1e-3)},
          {"frames_with_tags", a.frames_with_tags}, {"frames_with_world_tag", a.frames_with_world},
          {"unknown_tags", a.unknown_tags}, {"objects", objects}, {"handling_order", order}};
}

int run_demo(const RunCliOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Scenario scenario = load_scenario(o.scenario);
  CameraFile camera = load_camera_file(o.camera);
  check_camera(camera, o.camera);
  const perception::SceneRegistry registry = load_registry_file(o.scene);
  const SceneMatch match = match_scene(registry, scenario, o.scene);
  std::string model_note;
  std::optional<policy::PolicyModel> model = load_demo_model(o.model, o.model_given, scenario, match, &model_note);
  spdlog::info("run: {}", model_note);
  const std::string model_dir = o.model.empty() ? asset_path("models/default") : o.model;
  const fs::path out(o.out);
  fs::create_directories(out);

  DemoAnalysisConfig analysis;
  analysis.threads = o.threads;
  const DemoAnalysis demo = analyse_demo(o.video, camera, registry, scenario, match,
                                         model ? &*model : nullptr, out / "annotated.mp4", analysis,
                                         terminal_progress());
  check_video_matches(demo, registry, o);
  std::vector<ObjectTrack> tracks;
  for (const DemoObject& d : demo.objects) tracks.push_back(d.track);
  const ExtractedTask task = extract_task(tracks, demo.bins);

  json report = {{"video", o.video}, {"camera", o.camera}, {"scene", o.scene},
                 {"scenario", o.scenario}, {"model", model ? json(model_dir) : json(nullptr)},
                 {"model_note", model_note}};
  report["demo"] = demo_json(demo);
  report["nothing_to_imitate"] = task.steps.empty();
  if (task.steps.empty()) {
    report["nothing_to_imitate_reason"] = "no object went from the table into a bin in the video";
  }
  json others = json::array();
  for (const NotImitated& n : task.others) others.push_back({{"object", n.object}, {"reason", n.reason}});
  report["not_imitated"] = others;

  std::optional<ImitationResult> executed;
  double execution_wall = 0;
  if (!task.steps.empty() && !o.no_execute) {
    const Scenario exec = execution_scenario(scenario, match, demo.start);
    ImitationOptions io;
    io.rollout_video = out / "rollout.mp4";
    io.rollout_every = o.rollout_every;
    io.wrist_video = out / "wrist.mp4";
    io.servo_plot = out / "servo.png";
    io.progress = terminal_progress();
    spdlog::info("run: executing {} step(s) in simulation", task.steps.size());
    const auto t0 = std::chrono::steady_clock::now();
    executed = imitate(exec, task.steps, io);
    execution_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  json steps = json::array();
  bool all_ok = !task.steps.empty();
  for (std::size_t i = 0; i < task.steps.size(); ++i) {
    const DemoStep& s = task.steps[i];
    const auto d = std::find_if(demo.objects.begin(), demo.objects.end(), [&](const DemoObject& x) { return x.name == s.object; });
    const auto [cls, source] = object_class(*d, demo);
    const auto bin = std::find_if(scenario.sim.bins.begin(), scenario.sim.bins.end(),
                                  [&](const sim::BinConfig& b) { return b.name == s.bin; });
    const bool accepts = bin != scenario.sim.bins.end() &&
                         std::find(bin->classes.begin(), bin->classes.end(), cls) != bin->classes.end();
    json step = {{"step", i + 1}, {"object", s.object}, {"class", cls}, {"bin", s.bin},
                 {"bin_accepts_class", accepts}};
    json timings = {{"demo_picked_s", round_to(s.picked_at_s, 1e-3)},
                    {"demo_placed_s", round_to(s.placed_at_s, 1e-3)},
                    {"demo_picked_frame", s.picked_frame}, {"demo_placed_frame", s.placed_frame}};
    if (model) {
      timings["demo_model_grasp_s"] = time_or_null(d->phase_first_s[std::size_t(control::Phase::kGrasp)]);
      timings["demo_model_release_s"] = time_or_null(d->phase_first_s[std::size_t(control::Phase::kRelease)]);
    }
    if (executed) {
      const StepOutcome& r = executed->steps[i];
      step["success"] = r.success;
      step["ended_in"] = r.ended_in.empty() ? json(nullptr) : json(r.ended_in);
      timings["sim_started_s"] = time_or_null(r.started_s);
      timings["sim_grasped_s"] = time_or_null(r.grasped_s);
      timings["sim_released_s"] = time_or_null(r.released_s);
      timings["sim_finished_s"] = time_or_null(r.finished_s);
      all_ok = all_ok && r.success;
    } else {
      step["success"] = nullptr;
    }
    step["timings"] = timings;
    step["used"] = {
        {"object_and_bin", "AprilTag poses in the video, world frame from the reference tag; object left the "
                           "table and came to rest inside the bin's footprint"},
        {"class", source == "model" ? "model (majority over " + std::to_string(d->frames_seen) + " frames)"
                                    : "scene file (no model)"},
        {"action", model ? "model: phases decoded over the whole video in the handling order (segment_phases)"
                          : "none (no model)"},
        {"execution", executed ? "visual-servo expert following the plan (wrist-camera IBVS; ground truth only "
                                 "for held/dropped/placed)"
                               : "not executed"}};
    steps.push_back(step);
  }
  report["task"] = steps;
  if (executed) {
    const EpisodeResult& e = executed->episode;
    json placed = json::array();
    for (const Placement& p : e.placed) {
      placed.push_back({{"object", p.object}, {"bin", p.bin.empty() ? json(nullptr) : json(p.bin)}});
    }
    report["execution"] = {{"executed", true}, {"success", all_ok}, {"duration_s", round_to(e.duration_s, 1e-3)},
                           {"sim_time_s", round_to(e.sim_time_s, 1e-3)}, {"timed_out", e.timed_out},
                           {"arm_clear", e.arm_clear}, {"wall_time_s", round_to(e.wall_time_s, 1e-3)},
                           {"placed", placed}};
  } else {
    report["execution"] = {{"executed", false},
                           {"reason", task.steps.empty() ? "nothing to imitate" : "--no-execute"}};
  }
  json outputs = {{"report", (out / "report.json").string()}, {"annotated", (out / "annotated.mp4").string()}};
  if (executed) {
    outputs["rollout"] = (out / "rollout.mp4").string();
    outputs["wrist"] = (out / "wrist.mp4").string();
    if (fs::exists(out / "servo.png")) outputs["servo_plot"] = (out / "servo.png").string();
  }
  report["outputs"] = outputs;
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  report["wall_time_s"] = {{"perception", round_to(demo.wall_time_s, 1e-3)},
                           {"execution", round_to(execution_wall, 1e-3)}, {"total", round_to(total, 1e-3)}};
  write_json_report(report, (out / "report.json").string());
  if (!o.json_path.empty()) write_json_report(report, o.json_path);

  if (o.json_path != "-") {
    if (task.steps.empty()) {
      std::cout << "run: nothing to imitate: no object went from the table into a bin in " << o.video << "\n";
    }
    for (const auto& s : report["task"]) {
      std::cout << "step " << s["step"].get<int>() << ": " << s["object"].get<std::string>() << " ("
                << s["class"].get<std::string>() << ") -> " << s["bin"].get<std::string>();
      if (executed) std::cout << (s["success"].get<bool>() ? ": done" : ": FAILED");
      std::cout << "\n";
    }
    std::cout << "run: wrote " << (out / "report.json").string() << " (" << model_note << ")\n";
  }
  if (task.steps.empty()) return kExitTaskFailed;
  if (executed && !all_ok) return kExitTaskFailed;
  return kExitOk;
}

int export_inputs(const RunCliOptions& o) {
  const Scenario scenario = load_scenario(o.scenario);
  const fs::path dir(o.export_inputs);
  fs::create_directories(dir);
  save_registry_file(dir / "scene.yaml", registry_from_scenario(scenario.sim));
  save_camera_xml(dir / "camera.xml", scene_camera_file(scenario));
  std::string wrote = (dir / "scene.yaml").string() + ", " + (dir / "camera.xml").string();
  for (const ScenarioCamera& c : scenario.cameras) {
    if (c.on_wrist) {
      save_camera_xml(dir / "wrist_camera.xml", CameraFile{c.view.cam, c.view.width, c.view.height, c.name});
      wrote += ", " + (dir / "wrist_camera.xml").string();
      break;
    }
  }
  std::cout << "run: wrote " << wrote << " from scenario " << o.scenario << "\n";
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& root, CommandBody& body) {
  auto o = std::make_shared<RunCliOptions>();
  auto* cmd = root.add_subcommand(
      "run", "The pick-place app: imitate a recorded demonstration video in simulation (default: the bundled demo)");
  cmd->add_option("--video", o->video, "demonstration video (default: assets/demo/scene.mp4; with --replay: "
                                       "assets/demo/wrist.mp4)");
  cmd->add_option("--camera", o->camera, "camera file of the video: ViSP XML or ROS YAML (default: "
                                         "assets/demo/camera.xml; with --replay: wrist_camera.xml)");
  cmd->add_option("--scene", o->scene, "scene registry YAML: tags of objects, bins, world (default: assets/demo/scene.yaml)");
  cmd->add_option("--scenario", o->scenario, "scenario that executes it: arm, geometry, cameras")
      ->capture_default_str();
  auto* model = cmd->add_option("--model", o->model,
                                "policy model directory (default: assets/models/default; without one, classes "
                                "come from the scene file)");
  cmd->add_option("--out", o->out, "output folder: report.json, annotated.mp4, rollout.mp4, servo.png")
      ->capture_default_str();
  cmd->add_option("--json", o->json_path, "also write the report to FILE ('-' = stdout)");
  cmd->add_option("--threads", o->threads, "tag detector threads on the demonstration video")
      ->check(CLI::Range(1, 64))->capture_default_str();
  cmd->add_option("--rollout-every", o->rollout_every,
                  "rollout.mp4 gets every N-th control tick (2: 15 fps at 30 Hz; each 640x480 frame "
                  "costs a render)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_flag("--no-execute", o->no_execute, "perceive and extract the task only, do not simulate");
  cmd->add_flag("--replay", o->replay,
                "wrist-camera video: per frame, the decisions and commands the policy would send "
                "(JSON Lines, out/replay.jsonl), without simulating");
  cmd->add_option("--export-inputs", o->export_inputs,
                  "write DIR/scene.yaml, camera.xml, wrist_camera.xml implied by --scenario (for videos "
                  "rendered from it), then exit");
  cmd->footer("Exit codes: 0 every demonstrated step was executed (or extracted, with --no-execute), "
              "1 bad input or failure (one line on stderr), 2 bad command line, 3 a step failed in "
              "simulation or the video shows nothing to imitate.");
  cmd->callback([o, model, &body] {
    o->model_given = model->count() > 0;
    const std::string demo = asset_path("demo") + "/";
    if (o->scene.empty()) o->scene = demo + "scene.yaml";
    if (o->replay) {
      if (o->video.empty()) o->video = demo + "wrist.mp4";
      if (o->camera.empty()) o->camera = demo + "wrist_camera.xml";
      body = [o] {
        ReplayOptions r;
        r.video = o->video;
        r.camera = o->camera;
        r.scene = o->scene;
        r.scenario = o->scenario;
        r.model = o->model;
        r.model_given = o->model_given;
        r.out = o->json_path.empty() ? fs::path(o->out) / "replay.jsonl" : fs::path(o->json_path);
        r.progress = terminal_progress();
        const ReplaySummary s = run_replay(r);
        if (r.out != "-") {
          std::cout << "replay: " << s.frames << " frames, " << s.with_tags << " with tags, "
                    << s.with_command << " with a command; wrote " << r.out.string() << " ("
                    << s.model_note << ")\n";
        }
        return int(kExitOk);
      };
      return;
    }
    if (o->video.empty()) o->video = demo + "scene.mp4";
    if (o->camera.empty()) o->camera = demo + "camera.xml";
    if (!o->export_inputs.empty()) {
      body = [o] { return export_inputs(*o); };
    } else {
      body = [o] { return run_demo(*o); };
    }
  });
}

}  // namespace vbc::app
