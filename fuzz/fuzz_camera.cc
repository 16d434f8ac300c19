#include "fuzz/fuzz_entries.h"

#include "vbc/camera/calibration_io.h"
#include "vbc/camera/qualisys_io.h"
#include "fuzz/fuzz_common.h"

namespace vbc::fuzz {

namespace fs = std::filesystem;

void CamerasJson(const uint8_t* data, size_t size) {
  const fs::path path = WriteInput("cameras.json", data, size);
  Expect([&] { ReadCamerasJson(path); });
}

void CamerasEasyMocap(const uint8_t* data, size_t size) {
  if (size == 0) return;
  const size_t split = 1 + static_cast<size_t>(data[0]) * (size - 1) / 255;  // in [1, size]
  const fs::path intri = WriteInput("intri.yml", data + 1, split - 1);
  const fs::path extri = WriteInput("extri.yml", data + split, size - split);
  Expect([&] { ReadCamerasEasyMocap(CalibrationReadOptions{}, intri, extri); });
}

void CamerasQualisys(const uint8_t* data, size_t size) {
  Expect([&] { ParseQualisysCalibration(Text(data, size), "fuzz.qca.txt"); });
}

}  // namespace vbc::fuzz
