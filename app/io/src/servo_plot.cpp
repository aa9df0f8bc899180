#include "vbc/app/io/servo_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/common/atomic_file.hpp"

namespace vbc::app {
namespace {

struct Panel {
  const char* label;
  double (*value)(const ServoTraceSample&);
  cv::Scalar color;
};

double log_feature(const ServoTraceSample& s) { return std::log10(std::max(s.feature_error, 1e-12)); }
double position_mm(const ServoTraceSample& s) { return s.position_error * 1e3; }
double rotation_deg(const ServoTraceSample& s) { return s.rotation_error * 180.0 / M_PI; }

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, std::fabs(v) >= 100 ? "%.0f" : "%.2g", v);
  return buf;
}

}  // namespace

cv::Mat draw_servo_plot(const std::vector<ServoTraceSample>& trace, const std::string& title,
                        cv::Size size) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const Panel panels[3] = {{"log10 feature error", log_feature, cv::Scalar(160, 60, 20)},
                           {"position error [mm]", position_mm, cv::Scalar(30, 120, 30)},
                           {"rotation error [deg]", rotation_deg, cv::Scalar(30, 30, 190)}};
  const int left = 80, right = 20, top = 40, bottom = 40, gap = 30;
  const int w = size.width - left - right;
  const int h = (size.height - top - bottom - 2 * gap) / 3;
  const double t_end = trace.empty() ? 1.0 : std::max(trace.back().t, 1e-6);
  auto x_of = [&](double t) { return left + static_cast<int>(std::lround(w * t / t_end)); };
  cv::putText(img, title, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);

  for (int p = 0; p < 3; ++p) {
    const int y0 = top + p * (h + gap);
    // Phase bands, alternating shades, labelled in the first panel.
    std::size_t begin = 0;
    for (std::size_t i = 1; i <= trace.size(); ++i) {
      if (i < trace.size() && trace[i].phase == trace[begin].phase) continue;
      const int xa = x_of(trace[begin].t), xb = x_of(trace[i - 1].t);
      const int shade = static_cast<int>(trace[begin].phase) % 2 ? 235 : 248;
      cv::rectangle(img, {xa, y0}, {std::max(xb, xa + 1), y0 + h},
                    cv::Scalar(shade, shade, shade), cv::FILLED);
      if (p == 0) {
        cv::putText(img, std::string(control::phase_name(trace[begin].phase)), {xa + 2, y0 + 12},
                    cv::FONT_HERSHEY_PLAIN, 0.8, {90, 90, 90}, 1, cv::LINE_AA);
      }
      begin = i;
    }
    // Value range over the servoing ticks.
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const auto& s : trace) {
      if (!s.servoing) continue;
      const double v = panels[p].value(s);
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (!(lo <= hi)) lo = 0, hi = 1;
    if (p > 0) lo = std::min(lo, 0.0);
    if (hi - lo < 1e-9) hi = lo + 1;
    auto y_of = [&](double v) { return y0 + h - static_cast<int>(std::lround(h * (v - lo) / (hi - lo))); };
    cv::rectangle(img, {left, y0}, {left + w, y0 + h}, {0, 0, 0}, 1);
    cv::putText(img, panels[p].label, {left + 5, y0 + h - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                panels[p].color, 1, cv::LINE_AA);
    cv::putText(img, fmt(hi), {5, y0 + 12}, cv::FONT_HERSHEY_PLAIN, 1.0, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, fmt(lo), {5, y0 + h}, cv::FONT_HERSHEY_PLAIN, 1.0, {0, 0, 0}, 1, cv::LINE_AA);
    // The curve, broken where the servo did not run and at each phase change.
    bool have_prev = false;
    cv::Point prev;
    for (std::size_t i = 0; i < trace.size(); ++i) {
      const ServoTraceSample& s = trace[i];
      const double v = panels[p].value(s);
      if (!s.servoing || !std::isfinite(v) || (i > 0 && trace[i - 1].phase != s.phase)) {
        have_prev = false;  // a new phase starts a new curve
      }
      if (!s.servoing || !std::isfinite(v)) continue;
      const cv::Point pt(x_of(s.t), y_of(v));
      if (have_prev) cv::line(img, prev, pt, panels[p].color, 2, cv::LINE_AA);
      prev = pt;
      have_prev = true;
    }
  }
  const int yb = top + 3 * h + 2 * gap;
  cv::putText(img, "0 s", {left, yb + 18}, cv::FONT_HERSHEY_PLAIN, 1.0, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, fmt(t_end) + " s", {left + w - 50, yb + 18}, cv::FONT_HERSHEY_PLAIN, 1.0,
              {0, 0, 0}, 1, cv::LINE_AA);
  return img;
}

void write_servo_plot(const std::filesystem::path& png, const std::vector<ServoTraceSample>& trace,
                      const std::string& title) {
  const cv::Mat img = draw_servo_plot(trace, title);
  std::error_code ec;
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path(), ec);
  const std::filesystem::path tmp = common::temporary_sibling(png);
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.string(), img);
  } catch (const cv::Exception& e) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot write servo plot " + png.string() + ": " + e.what());
  }
  if (!ok) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot write servo plot " + png.string());
  }
  common::commit_file(tmp, png);
}

ErrorSummary summarize(std::vector<double> values) {
  ErrorSummary s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  const std::size_t n = values.size();
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(n)));
  s.p95 = values[std::min(n, std::max<std::size_t>(rank, 1)) - 1];
  s.max = values.back();
  return s;
}

}  // namespace vbc::app
