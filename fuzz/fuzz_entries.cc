#include "fuzz/fuzz_entries.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "vbc/actor/actor_gltf.h"
#include "vbc/camera/calibration_io.h"
#include "vbc/camera/qualisys_io.h"
#include "vbc/database/blobs.h"
#include "vbc/motion/bvh_validate.h"
#include "vbc/motion/motion_import.h"
#include "vbc/query/query.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/util/exception.h"

namespace vbc::fuzz {
namespace {

namespace fs = std::filesystem;

// The parsers read files: each input is written to this process's own scratch folder first.
const fs::path& ScratchFolder() {
  static const fs::path folder = [] {
    const fs::path f = fs::temp_directory_path() / ("vbc_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(f);
    return f;
  }();
  return folder;
}

fs::path WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const fs::path path = ScratchFolder() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

std::string Text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

// Runs `read`; an InputError is the expected answer to bad input, anything else escapes.
template <typename Read>
void Expect(const Read& read) {
  try {
    read();
  } catch (const InputError&) {
  }
}

}  // namespace

void Bvh(const uint8_t* data, size_t size) {
  const std::string text = Text(data, size);
  bool valid = false;
  Expect([&] {
    ValidateBvh(text, "fuzz.bvh");
    valid = true;
  });
  if (!valid) return;
  const fs::path path = WriteInput("fuzz.bvh", data, size);
  Expect([&] { ImportMotion(MotionImportOptions{}, path); });
}

void ActorGlb(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("fuzz.glb", data, size);
  Expect([&] { LoadActorGlb(path); });
}

void CamerasJson(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("cameras.json", data, size);
  Expect([&] { ReadCamerasJson(path); });
}

void CamerasEasyMocap(const uint8_t* data, size_t size) {
  const size_t split = size == 0 ? 0 : 1 + static_cast<size_t>(data[0]) * (size - 1) / 255;
  const fs::path intri = WriteInput("intri.yml", data + (size == 0 ? 0 : 1), split == 0 ? 0 : split - 1);
  const fs::path extri = WriteInput("extri.yml", data + split, size - split);
  Expect([&] { ReadCamerasEasyMocap(CalibrationReadOptions{}, intri, extri); });
}

void CamerasQualisys(const uint8_t* data, size_t size) {
  Expect([&] { ParseQualisysCalibration(Text(data, size), "fuzz.qca.txt"); });
}

void Query(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("query.json", data, size);
  Expect([&] { ReadQuery(path); });
}

void Plan(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("plan.json", data, size);
  Expect([&] { ReadPlanJson(path); });
}

void Blobs(const uint8_t* data, size_t size) {
  // The first byte picks the pose's joint count and the visibility's facet count; the rest is cut
  // into the four blobs at fixed proportions, so every length is reached.
  if (size == 0) return;
  const int num_joints = data[0] % 40;
  const int num_facets = data[0] * 7;
  const std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  const size_t q = rest.size() / 4;
  Expect([&] { DecodeJoints(rest.substr(0, q), "joints"); });
  Expect([&] { DecodeCenter(rest.substr(q, q), "center"); });
  Expect([&] { DecodePose(rest.substr(2 * q, q), num_joints, "pose"); });
  Expect([&] { DecodeVisibility(rest.substr(3 * q), num_facets, "visibility"); });
}

const std::vector<NamedEntry>& Entries() {
  static const std::vector<NamedEntry> entries = {
      {"bvh", &Bvh},           {"actor_glb", &ActorGlb},   {"cameras_json", &CamerasJson},
      {"cameras_easymocap", &CamerasEasyMocap}, {"cameras_qualisys", &CamerasQualisys},
      {"query", &Query},       {"plan", &Plan},            {"blobs", &Blobs},
  };
  return entries;
}

}  // namespace vbc::fuzz
