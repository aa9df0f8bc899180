#pragma once
/// @file
/// What the renderer draws: plain shapes with a world pose, a colour and an optional texture.
/// The world produces them from its Simbody decorations and tags; the renderer needs nothing
/// else, so it can be tested (and reused) without a simulation.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/sim/sim_config.hpp"

namespace vbc::sim {

/// A triangle mesh in its own frame (vertices [m], three indices per triangle).
struct TriangleMesh {
  std::vector<float> vertices;        ///< x, y, z per vertex
  std::vector<unsigned> triangles;    ///< 3 vertex indices per face, counter-clockwise
};

/// One drawable item.
struct Visual {
  enum class Kind {
    kBox,       ///< half extents (a, b, c) along x, y, z
    kCylinder,  ///< radius a, half length b, along z
    kSphere,    ///< radius a
    kQuad,      ///< textured square-ish plate in the xy plane: half extents (a, b), normal +z
    kMesh,      ///< `mesh`, scaled by (a, b, c)
  };
  Kind kind = Kind::kBox;
  vpHomogeneousMatrix w_M_v;  ///< pose of the item in the world
  double a = 0, b = 0, c = 0;
  Rgb color = {0.6, 0.6, 0.6};
  double opacity = 1;
  /// kQuad: RGB texture (CV_8UC3) spanning the whole quad, row 0 at +y... see Renderer; the
  /// key identifies it in the renderer's texture cache (same key = same pixels).
  cv::Mat texture;
  std::string texture_key;
  std::shared_ptr<const TriangleMesh> mesh;  ///< kMesh only
  std::string mesh_key;
};

}  // namespace vbc::sim
