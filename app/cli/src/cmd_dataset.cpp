// `vbc dataset`: what an episode dataset holds (info), and its interchange with robomimic's
// HDF5 layout (export, import).

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/io/calibration_io.hpp"
#include "vbc/app/io/dataset_summary.hpp"
#include "vbc/app/io/robomimic_file.hpp"
#include "vbc/policy/verify_dataset.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct InfoOptions {
  fs::path dataset;
  std::string json;
};

struct VerifyOptions {
  fs::path dataset;
  std::string json;
  bool clean = false;
};

struct ExportOptions {
  fs::path dataset, out;
  std::string format = "robomimic";
  std::string json;
  double valid_ratio = 0.1;
  bool no_next_obs = false;
  int compression = 4;
};

struct ImportOptions {
  fs::path file, out;
  double fps = 0.0;  // 0: the file's
  std::string json;
};

// A progress bar that appears with the first frame (the total is known only then).
FrameProgress frame_bar(const std::string& label, std::shared_ptr<std::unique_ptr<ProgressBar>> bar) {
  return [label, bar](std::size_t done, std::size_t total) {
    if (!*bar) *bar = std::make_unique<ProgressBar>(label, total);
    (*bar)->advance(1);
    if (done == total) (*bar)->finish();
  };
}

std::string counts_line(const std::vector<ClassCount>& counts, std::size_t none) {
  std::string line;
  for (const auto& c : counts) line += "  " + c.name + " " + std::to_string(c.frames);
  if (none > 0) line += "  (none) " + std::to_string(none);
  return line.empty() ? "  -" : line;
}

int run_info(const InfoOptions& o) {
  const DatasetSummary s = summarise_dataset(o.dataset);
  if (!o.json.empty()) write_json_report(summary_json(s), o.json);
  if (o.json == "-") return kExitOk;
  std::printf("dataset %s: %zu episodes (%zu successful), %zu frames (%zu to %zu per episode, %.1f s at %g fps)\n",
              o.dataset.string().c_str(), s.episodes, s.successful_episodes, s.frames, s.min_frames, s.max_frames,
              s.duration_s, s.info.fps);
  std::string cameras;
  for (const auto& c : s.info.cameras) {
    cameras += "  " + c.name + " " + std::to_string(c.width_px) + "x" + std::to_string(c.height_px);
  }
  std::printf("cameras:%s\n", cameras.empty() ? "  -" : cameras.c_str());
  std::printf("source: %s; roi: %s\n", s.info.source.empty() ? "-" : s.info.source.c_str(), s.info.roi.c_str());
  std::printf("object classes (frames):%s\n", counts_line(s.object_classes, s.frames_without_object).c_str());
  std::printf("action phases (frames):%s\n", counts_line(s.action_classes, s.frames_without_action).c_str());
  return kExitOk;
}

int run_verify(const VerifyOptions& o) {
  std::unique_ptr<ProgressBar> bar;
  const policy::DatasetCheck c = policy::verify_episode_dataset(o.dataset, [&](std::size_t done, std::size_t total) {
    if (!bar) bar = std::make_unique<ProgressBar>("verify", total);
    bar->advance(1);
    if (done == total) bar.reset();
  });
  bar.reset();
  const std::size_t cleaned = o.clean ? policy::remove_interrupted_writes(o.dataset) : 0;
  json interrupted = json::array();
  for (const auto& p : c.interrupted) interrupted.push_back(p.string());
  const json report = {{"dataset", o.dataset.string()}, {"ok", c.ok()}, {"episodes", c.episodes},
                       {"frames", c.frames}, {"seeds", c.seeds}, {"problems", c.problems},
                       {"interrupted_writes", interrupted}, {"removed_interrupted_writes", cleaned}};
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    for (const auto& p : c.problems) std::fprintf(stderr, "problem: %s\n", p.c_str());
    std::printf("dataset verify %s: %s: %zu episodes, %zu frames, %zu problem(s)", o.dataset.string().c_str(),
                c.ok() ? "ok" : "FAILED", c.episodes, c.frames, c.problems.size());
    if (!c.interrupted.empty()) {
      std::printf("; %zu unfinished episode folder(s) of an interrupted run%s", c.interrupted.size(),
                  o.clean ? (", " + std::to_string(cleaned) + " removed").c_str() : " (--clean removes them)");
    }
    std::printf("\n");
  }
  return c.ok() ? kExitOk : kExitFailure;
}

int run_export(const ExportOptions& o) {
  RobomimicExportOptions options;
  options.valid_ratio = o.valid_ratio;
  options.next_obs = !o.no_next_obs;
  options.compression = o.compression;
  auto bar = std::make_shared<std::unique_ptr<ProgressBar>>();
  const RobomimicExportResult r = export_robomimic(o.dataset, o.out, options, frame_bar("export", bar));
  bar->reset();
  const json report = {{"dataset", o.dataset.string()}, {"out", o.out.string()}, {"format", o.format},
                       {"demos", r.demos}, {"samples", r.samples}, {"cameras", r.cameras},
                       {"action_scale", r.action_scale}, {"train", r.train}, {"valid", r.valid}};
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    std::cout << "dataset export: " << r.demos << " demos, " << r.samples << " samples into " << o.out.string()
              << " (" << r.train.size() << " train, " << r.valid.size() << " valid)\n";
  }
  return kExitOk;
}

int run_import(const ImportOptions& o) {
  RobomimicImportOptions options;
  if (o.fps > 0) options.fps = o.fps;
  auto bar = std::make_shared<std::unique_ptr<ProgressBar>>();
  const RobomimicImportResult r = import_robomimic(o.file, o.out, options, frame_bar("import", bar));
  bar->reset();
  const json report = {{"file", o.file.string()}, {"out", o.out.string()}, {"vbc_file", r.vbc_file},
                       {"demos", r.demos}, {"samples", r.samples}, {"fps", r.fps},
                       {"scene_key", r.scene_key}, {"wrist_key", r.wrist_key}, {"ignored_keys", r.ignored_keys}};
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    std::cout << "dataset import: " << r.demos << " episodes, " << r.samples << " frames into " << o.out.string()
              << (r.vbc_file ? " (vbc labels restored)" : " (unlabelled: not written by vbc)") << "\n";
  }
  return kExitOk;
}

}  // namespace

void add_dataset_command(CLI::App& root, CommandBody& body) {
  auto* cmd = root.add_subcommand("dataset", "Inspect an episode dataset; export it to, or import it from, robomimic HDF5");
  cmd->require_subcommand(1);

  auto info = std::make_shared<InfoOptions>();
  auto* c = cmd->add_subcommand("info", "Counts of an episode dataset: episodes, frames, cameras, frames per class");
  c->add_option("dataset", info->dataset, "episode dataset folder (vbc collect's)")->required()->check(CLI::ExistingDirectory);
  c->add_option("--json", info->json, "write the counts as JSON to FILE ('-' = stdout)");
  c->callback([info, &body] { body = [info] { return run_info(*info); }; });

  auto ve = std::make_shared<VerifyOptions>();
  c = cmd->add_subcommand("verify", "Check that an episode dataset is whole: every file loads and matches its recorded "
                                    "size and CRC-32, videos hold one frame per frames.csv row");
  c->add_option("dataset", ve->dataset, "episode dataset folder")->required()->check(CLI::ExistingDirectory);
  c->add_flag("--clean", ve->clean, "remove the unfinished episode folders of writers that no longer run");
  c->add_option("--json", ve->json, "write the result as JSON to FILE ('-' = stdout)");
  c->footer("Exit code 0 when the dataset verifies, 1 with a line per problem otherwise. What a killed "
            "vbc collect or vbc sim --record leaves is a dataset that verifies; their rerun completes it.");
  c->callback([ve, &body] { body = [ve] { return run_verify(*ve); }; });

  auto ex = std::make_shared<ExportOptions>();
  c = cmd->add_subcommand("export", "Write an episode dataset as a robomimic HDF5 file (one demo per episode)");
  c->add_option("dataset", ex->dataset, "episode dataset folder")->required()->check(CLI::ExistingDirectory);
  c->add_option("--out", ex->out, "HDF5 file to write (replaced whole when complete)")->required();
  c->add_option("--format", ex->format, "the layout written")->check(CLI::IsMember({"robomimic"}))->capture_default_str();
  c->add_option("--valid-ratio", ex->valid_ratio,
                "fraction of demos in mask/valid, chosen as robomimic's split_train_val.py --ratio does (seed 0)")
      ->check(CLI::Range(0.0, 0.99))->capture_default_str();
  c->add_flag("--no-next-obs", ex->no_next_obs,
              "leave out next_obs/ (halves the file; robomimic then needs train.hdf5_load_next_obs false)");
  c->add_option("--compression", ex->compression, "gzip level of the images, 0 (none) to 9")
      ->check(CLI::Range(0, 9))->capture_default_str();
  c->add_option("--json", ex->json, "write a JSON report to FILE ('-' = stdout)");
  c->footer("Layout: docs/formats.md, \"robomimic HDF5\". Actions are the camera twist and gripper divided by a "
            "per-column power of two (env_args.vbc.action_scale), in [-1, 1] and undone exactly on import.");
  c->callback([ex, &body] { body = [ex] { return run_export(*ex); }; });

  auto im = std::make_shared<ImportOptions>();
  c = cmd->add_subcommand("import", "Read a robomimic HDF5 file into a new episode dataset (videos re-encoded)");
  c->add_option("file", im->file, "robomimic HDF5 file (vbc's export, or any with obs/<camera>_image and actions)")
      ->required()->check(CLI::ExistingFile);
  c->add_option("--out", im->out, "episode dataset folder to create (must not exist, or be empty)")->required();
  c->add_option("--fps", im->fps, "frame rate of the videos (default: the file's, else 20)")->check(CLI::PositiveNumber);
  c->add_option("--json", im->json, "write a JSON report to FILE ('-' = stdout)");
  c->footer("A file vbc exported gives its labels back exactly; another robomimic file gives unlabelled frames, its "
            "first camera as scene.mp4 and an eye-in-hand one as wrist.mp4.");
  c->callback([im, &body] { body = [im] { return run_import(*im); }; });
}

}  // namespace vbc::app
