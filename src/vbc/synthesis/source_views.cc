#include "vbc/synthesis/source_views.h"

#include "vbc/util/exception.h"

namespace vbc::synthesis {

SourceViews::SourceViews(const SourceViewOptions& options, const Database* database, const Actor* actor,
                         const std::vector<Camera>* cameras, const std::vector<uint8_t>* closed_faces,
                         const ConnectedParts* connected, const Relighter* relighter)
    : options_(options),
      database_(database),
      actor_(actor),
      cameras_(cameras),
      closed_faces_(closed_faces),
      connected_(connected),
      relighter_(relighter),
      cache_(std::make_unique<LruCache<SourceRef, SourceView>>(static_cast<size_t>(options.cache_mb) << 20)) {}

std::shared_ptr<const SourceView> SourceViews::Load(const SourceRef& r) const {
  return cache_->GetOrMake(r, [&] { return Make(r); }, [](const SourceView& s) {
    const RasterBuffers& b = s.view.buffers;
    return s.image.total() * s.image.elemSize() + s.mask.total() + s.ghost.total() +
           (s.view.positions.size() + s.view.normals.size() + s.view.irradiance.size()) * sizeof(Vec3f) +
           b.depth.size() * sizeof(float) +
           b.face_id.size() * sizeof(int32_t) + b.labels.size() + b.coverage.size() +
           b.barycentrics.size() * sizeof(Vec2f);
  });
}

SourceView SourceViews::Make(const SourceRef& r) const {
  SourceView s;
  const std::optional<FramePose> pose = database_->LoadFramePose(r.sequence_id, r.frame, PoseKind::kTracked);
  if (!pose)
    throw InputError(database_->folder().string(), "",
                     fmt::format("sequence {} frame {} has no tracked pose", r.sequence_id, r.frame));
  s.view = RenderMesh(*actor_, pose->pose, (*cameras_)[r.camera], 1, false, closed_faces_);
  s.camera = r.camera;
  s.view.irradiance = relighter_->VertexIrradiance(s.view);
  s.image = database_->ReadImage(r.sequence_id, r.frame, r.camera);
  s.mask = ErodedSourceMask(database_->ReadMask(r.sequence_id, r.frame, r.camera), options_.mask_erode_px);
  s.ghost = DiscontinuityMask(s.view, *connected_, options_.depth_edge_m, DeghostRadius(options_.deghost_px, s.view.width));
  s.view.buffers.scratch = RasterScratch();  // the rasterizer's working memory, not needed again
  return s;
}

}  // namespace vbc::synthesis
