// ImageFolder: <root>/<class>/<image>, the layout of torchvision's ImageFolder.
#include <algorithm>
#include <cctype>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;

namespace {

bool is_image(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp";
}

}  // namespace

Dataset read_image_folder(const fs::path& root) {
  if (!fs::is_directory(root)) throw std::runtime_error("'" + root.string() + "' is not a folder");
  std::vector<fs::path> class_dirs;
  for (const auto& e : fs::directory_iterator(root)) {
    if (e.is_directory() && e.path().filename().string()[0] != '.') class_dirs.push_back(e.path());
  }
  if (class_dirs.empty()) {
    throw std::runtime_error("'" + root.string() + "' is empty: an ImageFolder needs one " +
                             "sub-folder of images per class");
  }
  std::sort(class_dirs.begin(), class_dirs.end());
  Dataset data;
  data.format = "imagefolder";
  data.root = root;
  HeadSpec head{kObjectHead, {}};
  for (const auto& dir : class_dirs) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file() && is_image(e.path())) files.push_back(e.path());
    }
    if (files.empty()) {
      throw std::runtime_error("class '" + dir.filename().string() + "' has no images (" +
                               dir.string() + ")");
    }
    std::sort(files.begin(), files.end());
    const int label = static_cast<int>(head.classes.size());
    head.classes.push_back(dir.filename().string());
    for (const auto& f : files) {
      Sample s;
      s.group = static_cast<int>(data.samples.size());
      s.file = f.string();
      s.labels = {label};
      data.samples.push_back(std::move(s));
    }
  }
  if (head.classes.size() < 2) {
    throw std::runtime_error("'" + root.string() + "' has one class only; a classifier needs two");
  }
  data.heads.push_back(std::move(head));
  // The first image stands for all: the loader refuses a set of mixed sizes or channels.
  const cv::Mat first = cv::imread(data.samples.front().file, cv::IMREAD_UNCHANGED);
  if (first.empty()) throw std::runtime_error("cannot decode image '" + data.samples.front().file + "'");
  data.channels = first.channels() <= 2 ? 1 : 3;  // grey (+ alpha) or colour (+ alpha)
  data.native_side = std::max(first.rows, first.cols);
  return data;
}

}  // namespace vbc::policy
