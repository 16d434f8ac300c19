// Source views of synthesis: a database frame-view (image, mask, tracked pose) rendered from its
// pose, with deghosting's band (paper §6: source pixels near depth and part-label discontinuities
// are not used), kept in a cache shared by all frames and threads.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/synthesis/mesh_view.h"
#include "vbc/synthesis/plan_frames.h"
#include "vbc/synthesis/relighting.h"
#include "vbc/synthesis/synth_options.h"
#include "vbc/util/lru_cache.h"

namespace vbc::synthesis {

struct SourceView {
  MeshView view;        // the tracked pose rendered by the database camera (irradiance: relighting's)
  int camera = -1;      // database camera index
  cv::Mat image, mask;  // CV_8UC3, CV_8UC1 (mask eroded by SourceViewOptions::mask_erode_px)
  cv::Mat ghost;        // CV_8UC1, 255 = not usable (deghosting)
};

// Loads source views on demand and keeps the most recently used within SourceViewOptions::cache_mb.
// Thread-safe. Everything it is given must outlive it.
class SourceViews {
 public:
  SourceViews(const SourceViewOptions& options, const Database* database, const Actor* actor,
              const std::vector<Camera>* cameras, const std::vector<uint8_t>* closed_faces,
              const ConnectedParts* connected, const Relighter* relighter);

  // The source view of `r`, from the cache when it holds it. InputError when the frame has no
  // tracked pose.
  std::shared_ptr<const SourceView> Load(const SourceRef& r) const;

  // Loads made (misses) and answered by the cache (hits), and the cache's size in bytes.
  int64_t loads() const { return static_cast<int64_t>(cache_->misses()); }
  int64_t hits() const { return static_cast<int64_t>(cache_->hits()); }
  size_t used_bytes() const { return cache_->used(); }

 private:
  SourceView Make(const SourceRef& r) const;

  SourceViewOptions options_;
  const Database* database_;
  const Actor* actor_;
  const std::vector<Camera>* cameras_;
  const std::vector<uint8_t>* closed_faces_;
  const ConnectedParts* connected_;
  const Relighter* relighter_;
  std::unique_ptr<LruCache<SourceRef, SourceView>> cache_;
};

}  // namespace vbc::synthesis
