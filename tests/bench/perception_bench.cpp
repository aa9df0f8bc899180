// Tag detection + pose, side by side on the same 640x480 frames with the same settings
// (36h11, decimate D, 1 thread, refine_edges, sharpening 0.25, 2 corrected bits):
//   Vbc_DetectAndPose      vbc::perception::TagDetector + estimate_tag_pose for every tag
//   Libapriltag_Detect     raw apriltag_detector_detect (no pose), the lower bound
//   ViSP_Detect            vpDetectorAprilTag::detect(I) (bundled libapriltag 3.1.1)
//   ViSP_DetectAndPose     vpDetectorAprilTag::detect(I, size, cam, cMo) (HOMOGRAPHY_VIRTUAL_VS)
//   Vbc_PoseOnly, ViSP_PoseOnly   the pose part alone, every tag of the frame
// Frames: 0 = visp-images-data AprilTag/AprilTag.pgm (real, 12 tags), 1 = the 36h11 640x480
// benchmark render (5 tags). Run: build/bench/bench_perception (see BENCHMARKS.md).

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <benchmark/benchmark.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/detection/vpDetectorAprilTag.h>
#include <visp3/io/vpImageIo.h>

#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_pose.hpp"

namespace {

namespace fs = std::filesystem;
namespace vp = vbc::perception;

struct Frame {
  vpImage<unsigned char> image;
  vpCameraParameters cam;
  double tag_size_m;
};

const Frame& frame(int index) {
  static const std::vector<Frame> frames = [] {
    const fs::path root = VBC_VISP_IMAGES_DIR;
    std::vector<Frame> out(2);
    vpImageIo::read(out[0].image, (root / "AprilTag/AprilTag.pgm").string());
    out[0].cam.initPersProjWithoutDistortion(615.1674805, 615.1675415, 312.1889954, 243.4373779);
    out[0].tag_size_m = 0.053;
    vpImageIo::read(out[1].image, (root / "AprilTag/benchmark/640x480/tag36_11_640x480.png").string());
    out[1].cam.initPersProjWithoutDistortion(700, 700, 320, 240);
    out[1].tag_size_m = 0.2;  // ids 0-2; 3-4 are half (the pose cost does not depend on it)
    return out;
  }();
  return frames.at(static_cast<std::size_t>(index));
}

void Vbc_DetectAndPose(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  vp::TagDetectorConfig config;
  config.quad_decimate = static_cast<double>(state.range(1));
  vp::TagDetector detector(config);
  std::size_t tags = 0;
  for (auto _ : state) {
    const auto detections = detector.detect(f.image);
    for (const auto& d : detections) {
      benchmark::DoNotOptimize(vp::estimate_tag_pose(d.corners, f.cam, f.tag_size_m));
    }
    tags = detections.size();
  }
  state.counters["tags"] = static_cast<double>(tags);
}

void Libapriltag_Detect(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family_bits(td, family, 2);
  td->quad_decimate = static_cast<float>(state.range(1));
  td->nthreads = 1;
  td->quad_sigma = 0.0f;
  td->refine_edges = true;
  td->decode_sharpening = 0.25;
  image_u8_t im{static_cast<int32_t>(f.image.getWidth()), static_cast<int32_t>(f.image.getHeight()),
                static_cast<int32_t>(f.image.getWidth()), const_cast<uint8_t*>(f.image.bitmap)};
  std::size_t tags = 0;
  for (auto _ : state) {
    zarray_t* detections = apriltag_detector_detect(td, &im);
    tags = static_cast<std::size_t>(zarray_size(detections));
    apriltag_detections_destroy(detections);
  }
  state.counters["tags"] = static_cast<double>(tags);
  apriltag_detector_destroy(td);
  tag36h11_destroy(family);
}

vpDetectorAprilTag visp_detector(double decimate) {
  vpDetectorAprilTag detector(vpDetectorAprilTag::TAG_36h11, vpDetectorAprilTag::HOMOGRAPHY_VIRTUAL_VS);
  detector.setAprilTagQuadDecimate(static_cast<float>(decimate));
  detector.setAprilTagNbThreads(1);
  detector.setAprilTagQuadSigma(0.0f);
  detector.setAprilTagRefineEdges(true);
  detector.setAprilTagDecodeSharpening(0.25);
  detector.setDisplayTag(false);
  return detector;
}

void ViSP_Detect(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  auto detector = visp_detector(static_cast<double>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(f.image));
  state.counters["tags"] = static_cast<double>(detector.getNbObjects());
}

void ViSP_DetectAndPose(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  auto detector = visp_detector(static_cast<double>(state.range(1)));
  std::vector<vpHomogeneousMatrix> poses;
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.detect(f.image, f.tag_size_m, f.cam, poses));
  }
  state.counters["tags"] = static_cast<double>(poses.size());
}

// The pose part alone, on the frame's detections: vbc's estimate_tag_pose for every tag, and
// ViSP's getPose (HOMOGRAPHY_VIRTUAL_VS) for every tag after one detect().
void Vbc_PoseOnly(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  vp::TagDetectorConfig config;
  config.quad_decimate = static_cast<double>(state.range(1));
  const auto detections = vp::TagDetector(config).detect(f.image);
  for (auto _ : state) {
    for (const auto& d : detections) {
      benchmark::DoNotOptimize(vp::estimate_tag_pose(d.corners, f.cam, f.tag_size_m));
    }
  }
  state.counters["tags"] = static_cast<double>(detections.size());
}

void ViSP_PoseOnly(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  auto detector = visp_detector(static_cast<double>(state.range(1)));
  detector.detect(f.image);
  const std::size_t n = detector.getNbObjects();
  vpHomogeneousMatrix c_M_t;
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) {
      benchmark::DoNotOptimize(detector.getPose(i, f.tag_size_m, f.cam, c_M_t));
    }
  }
  state.counters["tags"] = static_cast<double>(n);
}

// Args: {frame, decimate}.
void Cases(benchmark::internal::Benchmark* b) {
  b->Args({0, 1})->Args({1, 1})->Args({0, 2})->Unit(benchmark::kMillisecond);
}

BENCHMARK(Vbc_DetectAndPose)->Apply(Cases);
BENCHMARK(Libapriltag_Detect)->Apply(Cases);
BENCHMARK(ViSP_Detect)->Apply(Cases);
BENCHMARK(ViSP_DetectAndPose)->Apply(Cases);
BENCHMARK(Vbc_PoseOnly)->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(ViSP_PoseOnly)->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
