#pragma once
/// What the frames of one batch render share, so that a frame rebuilds only what changed:
/// OBJ files and cages read once (a cage sequence reads each frame's file once, and only
/// the files the latest frame used are kept), the refined OpenSubdiv topology and its
/// dicing built once per object and only re-evaluated for each frame's poses, the limit
/// mesh of an object that does not deform evaluated once, environment maps loaded once.
/// Pass the same cache to build_render_scene for every frame of a shot (in any order: a
/// frame's pixels do not depend on which frames were built before it).

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "src/core/image.h"
#include "src/render/motion.h"

namespace dermis {

class SceneCache {
 public:
  SceneCache();
  ~SceneCache();
  SceneCache(const SceneCache&) = delete;
  SceneCache& operator=(const SceneCache&) = delete;

  /// The mesh and cage reads and tessellators shared across frames.
  MeshCache& meshes() { return *meshes_; }
  const MeshCache& meshes() const { return *meshes_; }
  /// An image read once through `load` and kept for the cache's lifetime.
  const Image& image(const std::string& path, const std::function<Image(const std::string&)>& load);
  size_t images_loaded() const { return images_loaded_; }

 private:
  std::unique_ptr<MeshCache> meshes_;
  std::map<std::string, Image> images_;
  size_t images_loaded_ = 0;
};

/// What differs between two cages besides their positions (vertex and face counts, face
/// vertices, UV layout and values, crease, corner and hole tags, boundary settings), as a
/// phrase ("the crease tags differ"), or empty when they refine to the same topology.
std::string cage_topology_difference(const Cage& a, const Cage& b);

}  // namespace dermis
