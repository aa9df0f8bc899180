#include "plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace vbc::policy::detail {

namespace {

const cv::Scalar kColours[] = {{200, 80, 30}, {30, 120, 230}, {60, 170, 60}, {160, 60, 160}};

struct Series {
  std::string name;
  std::vector<double> y;
  cv::Scalar colour;
  bool dashed;
};

void panel(cv::Mat& img, const cv::Rect& area, const std::string& title, const std::vector<Series>& series,
           int epochs) {
  cv::rectangle(img, area, cv::Scalar(120, 120, 120), 1);
  cv::putText(img, title, {area.x + 5, area.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  double lo = 1e300, hi = -1e300;
  for (const auto& s : series) {
    for (double v : s.y) {
      if (std::isfinite(v)) { lo = std::min(lo, v); hi = std::max(hi, v); }
    }
  }
  if (lo > hi) return;
  if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", hi);
  cv::putText(img, buf, {area.x - 45, area.y + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "%.3g", lo);
  cv::putText(img, buf, {area.x - 45, area.br().y}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "epoch %d", epochs);
  cv::putText(img, buf, {area.br().x - 60, area.br().y + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1, cv::LINE_AA);
  auto at = [&](std::size_t i, double v) {
    const double fx = epochs > 1 ? static_cast<double>(i) / (epochs - 1) : 0.5;
    return cv::Point(area.x + static_cast<int>(fx * area.width),
                     area.br().y - static_cast<int>((v - lo) / (hi - lo) * area.height));
  };
  int legend_y = area.y + 15;
  for (const auto& s : series) {
    if (s.y.empty()) continue;
    for (std::size_t i = 1; i < s.y.size(); ++i) {
      if (s.dashed && i % 2 == 0) continue;
      cv::line(img, at(i - 1, s.y[i - 1]), at(i, s.y[i]), s.colour, 2, cv::LINE_AA);
    }
    for (std::size_t i = 0; i < s.y.size(); ++i) cv::circle(img, at(i, s.y[i]), 2, s.colour, cv::FILLED);
    cv::putText(img, s.name, {area.br().x - 150, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, s.colour, 1, cv::LINE_AA);
    legend_y += 15;
  }
}

}  // namespace

cv::Mat plot_learning_curves(const std::vector<EpochMetrics>& history, const std::vector<std::string>& heads) {
  cv::Mat img(320, 900, CV_8UC3, cv::Scalar::all(255));
  const int epochs = static_cast<int>(history.size());
  std::vector<Series> loss = {{"train loss", {}, kColours[0], false}, {"val loss", {}, kColours[1], true}};
  std::vector<Series> acc;
  for (std::size_t h = 0; h < heads.size(); ++h) {
    acc.push_back({"train " + heads[h], {}, kColours[(2 * h) % 4], false});
    acc.push_back({"val " + heads[h], {}, kColours[(2 * h + 1) % 4], true});
  }
  for (const auto& m : history) {
    loss[0].y.push_back(m.train_loss);
    if (!m.val_accuracy.empty()) loss[1].y.push_back(m.val_loss);
    for (std::size_t h = 0; h < heads.size(); ++h) {
      if (h < m.train_accuracy.size()) acc[2 * h].y.push_back(m.train_accuracy[h]);
      if (h < m.val_accuracy.size()) acc[2 * h + 1].y.push_back(m.val_accuracy[h]);
    }
  }
  panel(img, {60, 30, 370, 250}, "loss", loss, epochs);
  panel(img, {510, 30, 370, 250}, "accuracy", acc, epochs);
  return img;
}

cv::Mat plot_confusion(const HeadReport& r) {
  const int k = static_cast<int>(r.classes.size());
  const int cell = std::max(24, std::min(60, 600 / std::max(1, k)));
  const int left = 110, top = 40;
  cv::Mat img(top + k * cell + 110, std::max(left + k * cell + 20, 380), CV_8UC3, cv::Scalar::all(255));
  cv::putText(img, "head " + r.name + " (rows: true, columns: predicted)", {5, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  for (int t = 0; t < k; ++t) {
    std::size_t row = 0;
    for (int p = 0; p < k; ++p) row += r.confusion[t][p];
    for (int p = 0; p < k; ++p) {
      const double f = row ? static_cast<double>(r.confusion[t][p]) / row : 0.0;
      const cv::Rect c(left + p * cell, top + t * cell, cell, cell);
      const auto shade = static_cast<int>(255 * (1.0 - f));
      cv::rectangle(img, c, cv::Scalar(255, shade, shade), cv::FILLED);
      cv::rectangle(img, c, cv::Scalar(180, 180, 180), 1);
      cv::putText(img, std::to_string(r.confusion[t][p]), {c.x + 3, c.y + cell / 2 + 4},
                  cv::FONT_HERSHEY_SIMPLEX, 0.35, f > 0.5 ? cv::Scalar::all(255) : cv::Scalar::all(0), 1, cv::LINE_AA);
    }
    cv::putText(img, r.classes[t].substr(0, 14), {5, top + t * cell + cell / 2 + 4}, cv::FONT_HERSHEY_SIMPLEX,
                0.38, {0, 0, 0}, 1, cv::LINE_AA);
  }
  for (int p = 0; p < k; ++p) {
    cv::Mat label(20, 100, CV_8UC3, cv::Scalar::all(255));
    cv::putText(label, r.classes[p].substr(0, 14), {2, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.38, {0, 0, 0}, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = left + p * cell + (cell - 20) / 2;
    rotated.copyTo(img(cv::Rect(x, top + k * cell + 5, 20, 100)));
  }
  return img;
}

}  // namespace vbc::policy::detail
