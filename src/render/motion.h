#pragma once
/// Motion of one frame: the shutter's interval, and each object's geometry at the
/// motion time steps (transform blur through instances, deformation blur through mesh
/// sequences interpolated between frames), and subdivision cages tessellated once per
/// build and limit-evaluated at every step.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "geometry/accel.h"
#include "geometry/subdiv/cage.h"
#include "geometry/subdiv/tessellator.h"
#include "src/render/camera.h"
#include "src/scene/shot.h"

namespace dermis {

struct FrameMotion {
  MotionInterval interval;  ///< absolute frames
  bool blur = false;        ///< rays spread over the interval (shutter open)
  /// The frame's camera (as build_render_scene makes it): adaptive subdivision
  /// (`max_edge_pixels`) measures cage edges in its raster at mid-shutter. Null: adaptive
  /// subdivision is an error.
  std::shared_ptr<const Camera> camera;
  uint64_t max_triangles = 50'000'000;  ///< render.max_triangles, per subdivided object
  bool camera_animated = false;         ///< the camera has keys (adaptive rates change per frame)
};

/// The shutter interval when it is open; otherwise, when motion vectors are asked for,
/// [frame - 0.5, frame + 0.5] with every ray at its centre (geometry gets odd step counts
/// so that the centre step is exact); otherwise the instant `frame`. Also the frame's
/// camera and the triangle budget, for subdivision.
FrameMotion frame_motion(const Shot& shot, int frame);

/// Loads OBJ files once per build (mesh sequences reuse frames across objects/steps) and,
/// when kept across the builds of several frames (SceneCache), once per shot: each build
/// starts with start_build(), which drops what the previous build did not use. Also keeps
/// each subdivided object's Tessellator (refined topology, dicing, stencils) while its
/// cage topology is unchanged.
class MeshCache {
 public:
  MeshCache();
  ~MeshCache();
  const TriangleMesh& get(const std::string& path, const std::string& name);
  /// A subdivision cage with its tags (read_cage_obj).
  const Cage& cage(const std::string& path, const std::string& name);
  /// Only the vertex positions of a cage file (one frame of a cage sequence); errors name
  /// the object.
  const std::vector<Vec3>& cage_positions(const std::string& path, const std::string& name);

  /// The tessellation of the object `key` for `cage`: the one built before when
  /// `reusable` (its dicing does not depend on the frame: uniform, or adaptive with a
  /// static object and camera) and the cage has the topology and tags it was built from
  /// (cage_topology_difference); else a new one (counted by refinements()). The
  /// reference stays valid until the next start_build().
  const Tessellator& tessellator(const std::string& key, const Cage& cage, const SubdivSettings& settings,
                                 const TessellationOptions& options, bool reusable);
  /// The limit mesh of `key`'s tessellator at its own cage pose, evaluated once per
  /// tessellator (for objects that do not deform).
  const TriangleMesh& rest_mesh(const std::string& key);

  /// Begins the next build: drops files and tessellators the previous build did not use.
  void start_build();
  size_t refinements() const { return refinements_; }  ///< Tessellators built so far
  size_t files_read() const { return files_read_; }    ///< OBJ files parsed so far
  size_t files_held() const { return meshes_.size() + cages_.size() + cage_positions_.size(); }

 private:
  template <class T>
  struct Entry {
    T value;
    uint64_t used = 0;  // the build that last used it
  };
  struct TessEntry;
  template <class Map>
  void evict(Map& m);
  std::map<std::string, Entry<TriangleMesh>> meshes_;
  std::map<std::string, Entry<Cage>> cages_;
  std::map<std::string, Entry<std::vector<Vec3>>> cage_positions_;
  std::map<std::string, std::unique_ptr<TessEntry>> tessellators_;
  uint64_t build_ = 1;
  size_t refinements_ = 0, files_read_ = 0;
};

/// Load `o` for the frame and add it to `accel`; returns its object id. An object with
/// `subdiv` is read as a cage and tessellated once (geometry/subdiv's Tessellator), then
/// limit-evaluated at each motion time step. Throws dermis::Error for a sequence whose
/// topology changes (naming both files and counts), and, naming the object, for a bad
/// cage, bad settings or a tessellation above fm.max_triangles.
uint32_t add_object(Accel& accel, const ObjectDesc& o, const FrameMotion& fm, MeshCache& cache);

}  // namespace dermis
