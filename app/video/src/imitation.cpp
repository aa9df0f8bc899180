#include "vbc/app/video/imitation.hpp"

#include <unistd.h>

#include <memory>
#include <stdexcept>

#include <opencv2/videoio.hpp>

#include "vbc/common/atomic_file.hpp"

namespace vbc::app {

namespace fs = std::filesystem;

namespace {

// Forwards to the expert and keeps, per tick, what it worked on; optionally records the wrist
// camera images it was given.
class TracedPolicy : public Policy {
 public:
  struct Tick {
    double t;
    std::string phase, target;
  };

  TracedPolicy(Policy& inner, fs::path wrist_video, ProgressFactory progress)
      : inner_(inner), wrist_video_(std::move(wrist_video)), progress_(std::move(progress)) {}
  ~TracedPolicy() override {
    if (writer_.isOpened()) writer_.release();
    if (!committed_ && !temp_.empty()) {
      std::error_code ec;
      fs::remove(temp_, ec);
    }
  }

  std::string name() const override { return inner_.name(); }
  bool uses_ground_truth() const override { return inner_.uses_ground_truth(); }
  bool uses_images() const override { return inner_.uses_images(); }
  bool wants_image(std::size_t camera, long tick) const override {
    return inner_.wants_image(camera, tick) || (!wrist_video_.empty() && int(camera) == wrist_);
  }
  void reset(const Scenario& scenario, std::uint64_t seed) override {
    for (std::size_t i = 0; i < scenario.cameras.size() && wrist_ < 0; ++i) {
      if (scenario.cameras[i].on_wrist) wrist_ = int(i);
    }
    fps_ = scenario.control_rate;
    bar_ = start_progress(progress_, "execute", std::size_t(scenario.time_limit * scenario.control_rate));
    inner_.reset(scenario, seed);
  }
  Action act(const Observation& obs) override {
    Action a = inner_.act(obs);
    ticks_.push_back({obs.t, a.phase, a.target_object});
    if (bar_) bar_->advance(1, a.target_object.empty() ? a.phase : a.target_object + " " + a.phase);
    if (!wrist_video_.empty() && wrist_ >= 0 && std::size_t(wrist_) < obs.images.size() &&
        !obs.images[std::size_t(wrist_)].empty()) {
      const cv::Mat& image = obs.images[std::size_t(wrist_)];
      if (!writer_.isOpened()) {
        temp_ = common::temporary_sibling(wrist_video_);
        writer_.open(temp_.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps_, image.size());
        if (!writer_.isOpened()) throw std::runtime_error("cannot write video '" + wrist_video_.string() + "'");
      }
      writer_.write(image);
    }
    return a;
  }
  void finish() {
    if (bar_) bar_->finish();
    if (!writer_.isOpened()) return;
    writer_.release();
    common::commit_file(temp_, wrist_video_);
    committed_ = true;
  }
  const std::vector<Tick>& ticks() const { return ticks_; }

 private:
  Policy& inner_;
  fs::path wrist_video_, temp_;
  cv::VideoWriter writer_;
  bool committed_ = false;
  int wrist_ = -1;
  double fps_ = 30;
  std::vector<Tick> ticks_;
  ProgressFactory progress_;
  std::unique_ptr<ProgressSink> bar_;  // over the time limit's ticks (the policy may end sooner)
};

}  // namespace

ImitationResult imitate(const Scenario& scenario, const std::vector<DemoStep>& steps,
                        const ImitationOptions& options) {
  ExpertConfig config = options.expert;
  config.plan.clear();
  for (const DemoStep& s : steps) config.plan.push_back({s.object, s.bin});
  ExpertPolicy expert(config);
  const fs::path plots = options.servo_plot.empty()
                             ? fs::path()
                             : options.servo_plot.parent_path() / (".servo-plots.tmp-" + std::to_string(::getpid()));
  if (!plots.empty()) {
    fs::create_directories(plots);
    expert.set_plot_dir(plots);
  }
  RunOptions run;
  run.video = options.rollout_video;
  run.video_every = options.rollout_every;
  ImitationResult result;
  {
    TracedPolicy traced(expert, options.wrist_video, options.progress);
    EpisodeRunner runner(scenario, run);
    result.episode = runner.run(traced, 0);
    runner.finish();
    traced.finish();
    expert.flush_plot();
    for (const DemoStep& s : steps) {
      StepOutcome o;
      o.object = s.object;
      o.bin = s.bin;
      for (const Placement& p : result.episode.placed) {
        if (p.object == s.object) o.ended_in = p.bin;
      }
      o.success = o.ended_in == s.bin;
      for (const TracedPolicy::Tick& tick : traced.ticks()) {
        if (tick.target != s.object) continue;
        if (o.started_s < 0) o.started_s = tick.t;
        if (o.grasped_s < 0 && tick.phase == "lift") o.grasped_s = tick.t;
        if (o.released_s < 0 && tick.phase == "release") o.released_s = tick.t;
        o.finished_s = tick.t;
      }
      result.steps.push_back(o);
    }
  }
  if (!plots.empty()) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(plots)) {
      if (e.path().extension() == ".png") common::commit_file(e.path(), options.servo_plot);
    }
    fs::remove_all(plots, ec);
  }
  return result;
}

}  // namespace vbc::app
