// antialias: analytic silhouette coverage (nvdiffrast-style). It is what makes a rendered image a
// continuous function of the silhouette, so its backward pass gives gradients that move
// silhouette edges. Each pair of horizontally or vertically neighbouring pixels whose triangle ids
// differ is examined: the front triangle is picked by depth, the triangle edge crossing the
// segment between the two pixel centres is found, and if it is a silhouette edge (no neighbour
// triangle across it, or the neighbour folds onto the same side in screen space) the two colours
// are blended in proportion to where the edge crosses. Near silhouette vertices the crossing edge
// may belong to a neighbour of the front triangle; faces up to two steps away are searched then.
// Unlike nvdiffrast, pairs across an interior edge (the two triangles are neighbours) are blended
// the same way: flat-shaded images are then continuous in the vertex positions and their gradient
// includes the motion of interior edges; for continuous attributes the blend changes little.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/connectivity.h"
#include "gg/render/rasterize.h"

namespace gg {

// Blending rule for a pair (A = pixel holding the front triangle, B = the other one) whose
// silhouette edge crosses the segment between their centres at t in [0, 1] (0 at A's centre):
// if t > 1/2, B is covered by the front triangle over (t - 1/2) of its extent along the pair and
// becomes B + (t - 1/2)(A - B); if t < 1/2, A is uncovered over (1/2 - t) and becomes
// A + (1/2 - t)(B - A). Every pixel adds the changes from its (up to four) pairs.
//
// The op with its buffers kept between calls (one instance per concurrent view): backward() reuses
// the crossings found by the last forward(), which must have been given the same inputs. Copies
// start with empty buffers.
class Antialiaser {
 public:
  Antialiaser();
  ~Antialiaser();
  Antialiaser(const Antialiaser&);
  Antialiaser& operator=(const Antialiaser&);

  // background_pairs_only: examine only pairs with the background on one side. Pairs of two
  // covered pixels blend nothing and carry no gradient when the colour is the same on every
  // triangle (e.g. alpha alone), so the result is then the same as examining every pair.
  void forward(const std::vector<double>& color, int channels, const RasterOutput& rast,
               const Eigen::Ref<const MatX4d>& clip, const Eigen::Ref<const MatX3i>& F,
               const Connectivity& topology, std::vector<double>* out,
               bool background_pairs_only = false);
  // d_out: `channels` per pixel. Writes dL/dcolor to *d_color and adds dL/dclip to *d_clip.
  void backward(const std::vector<double>& color, int channels,
                const Eigen::Ref<const MatX4d>& clip, const std::vector<double>& d_out,
                std::vector<double>* d_color, MatX4d* d_clip);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gg
