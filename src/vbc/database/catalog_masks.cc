// Database: masks replaced by segmentation, background plates, segmentation records
// (catalog.h, "Masks and background plates").
#include <fmt/format.h>

#include "vbc/database/catalog.h"
#include "vbc/database/catalog_impl.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr const char* kSegmentationSchema = R"sql(
CREATE TABLE IF NOT EXISTS segmentation_sequences (
  sequence_id INTEGER PRIMARY KEY,
  summary TEXT NOT NULL);
)sql";

}  // namespace

void Database::WriteMask(int sequence_id, int frame, int camera, const cv::Mat& mask) {
  std::string ref;
  const std::string place = RowPlace(sequence_id, frame, camera);
  {
    std::lock_guard lock(impl_->mutex);
    impl_->RequireWritable();
    if (camera < 0 || camera >= NumCameras())
      throw InputError(impl_->catalog, place, fmt::format("no camera {}", camera));
    ref = impl_->Refs(sequence_id, frame, camera).second;
  }
  const Camera& cam = impl_->cameras[camera];
  if (mask.type() != CV_8UC1 || mask.cols != cam.width || mask.rows != cam.height) {
    throw InputError(impl_->catalog, place,
                     fmt::format("mask must be 8-bit single channel {}x{}, got {}x{} with {} channels",
                                 cam.width, cam.height, mask.cols, mask.rows, mask.channels()));
  }
  const SequenceInfo info = Sequence(sequence_id);
  const std::string written = impl_->store->WriteMask(info.name, cam.name, frame, mask);
  VBC_CHECK_EQ(written, ref);  // masks keep their reference (ImageStore::MaskRef)
}

void Database::WritePlate(int camera, const cv::Mat& plate) {
  std::lock_guard lock(impl_->mutex);
  impl_->RequireWritable();
  if (camera < 0 || camera >= NumCameras())
    throw InputError(impl_->catalog, "", fmt::format("no camera {}", camera));
  const Camera& cam = impl_->cameras[camera];
  if (plate.type() != CV_8UC3 || plate.cols != cam.width || plate.rows != cam.height) {
    throw InputError(impl_->folder.string(), fmt::format("camera '{}' plate", cam.name),
                     fmt::format("must be an 8-bit colour image of {}x{}, got {}x{} with {} channels",
                                 cam.width, cam.height, plate.cols, plate.rows, plate.channels()));
  }
  impl_->store->WritePlate(cam.name, plate);
}

cv::Mat Database::ReadPlate(int camera) const {
  const Camera& cam = impl_->cameras.at(camera);
  return impl_->store->ReadPlate(cam.name, cam.width, cam.height);
}

void Database::WriteSegmentation(int sequence_id, const Json& summary) {
  std::lock_guard lock(impl_->mutex);
  Impl& impl = *impl_;
  impl.RequireWritable();
  impl.GetSequence(sequence_id);  // InputError when unknown
  impl.sql->Exec(kSegmentationSchema);
  impl.sql->Prepare("INSERT OR REPLACE INTO segmentation_sequences (sequence_id, summary) VALUES (?, ?)")
      .Bind(1, sequence_id)
      .Bind(2, summary.dump())
      .Run();
}

std::vector<std::pair<int, Json>> Database::Segmentations() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<std::pair<int, Json>> out;
  if (!impl_->sql->TableExists("segmentation_sequences")) return out;
  SqliteStatement& s = impl_->sql->Prepare(
      "SELECT sequence_id, summary FROM segmentation_sequences ORDER BY sequence_id");
  while (s.Step()) {
    out.emplace_back(static_cast<int>(s.Int(0)),
                     ParseMeta(s.Text(1), "segmentation_sequences.summary", impl_->catalog));
  }
  return out;
}

}  // namespace vbc
