#pragma once
// Optical artifacts of an installation (paper §3.3-3.5), found by comparing
// the intended view with the physical view pixel by pixel, by face ids:
//   R  undesired reflections: sculpture seen where none is intended, or a
//      point of it seen a second time along another path (Fig. 9);
//   O  occlusions: the intended point hidden by the deformed sculpture
//      standing before the optics (Fig. 10a) or by another part of it (10b);
//   P  different propagation paths: a path other than the dominant one of
//      the optic it first meets (a second bounce, TIR inside glass, Fig. 11),
//      or a face stretched far
//      beyond its target size;
//   D  disparity (stereo placement only): a pixel otherwise right that shows
//      a face with a corner no position serves for both eyes (their paths
//      differ, or their rays diverge), so the pair of eyes reads it wrong.
#include <cstdint>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/render.h"

namespace anamorph::optics {

struct ArtifactOptions {
  double w_reflection = 0.1;  // w0: tolerated most, the whole image is still seen
  double w_occlusion = 1.0;   // w1
  double w_path = 1.0;        // w2
  double w_disparity = 1.0;   // w3
  double tolerance_px = 1.0;  // a physical pixel further than this from its intended place is wrong
  double max_stretch = 8.0;   // a face whose edges grow more than this over the median growth is stretched
  void Check() const;
};

enum ArtifactClass : std::uint8_t { kNoArtifact = 0, kReflection = 1, kOcclusion = 2, kPath = 3, kDisparity = 4 };

struct ArtifactReport {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixel_class;  // ArtifactClass per pixel
  int R = 0, O = 0, P = 0, D = 0;
  double E = 0;  // w0 R + w1 O + w2 P + w3 D, in pixels
  std::uint64_t dominant_signature = 0;  // of the first optic met (each optic has its own)
  int stretched_faces = 0;
};

// `deformed` holds the deformed mesh (faces index it); `paths` are the traced
// vertex paths; `target` is the target in the world frame.
ArtifactReport FindArtifacts(const mesh::TriMesh& target, const DeformResult& deformed, const VertexPaths& paths,
                             const ViewBuffer& intended, const ViewBuffer& physical, const Camera& camera,
                             const ArtifactOptions& options);

}  // namespace anamorph::optics
