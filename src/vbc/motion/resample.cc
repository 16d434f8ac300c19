#include "vbc/motion/resample.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "vbc/geometry/rotation.h"
#include "vbc/util/exception.h"
#include "vbc/util/limits.h"
#include "vbc/util/strings.h"

namespace vbc {

Motion ResampleMotion(const Motion& motion, double target_fps) {
  CheckFrameRate(motion.source, "resampling target", target_fps);
  ValidateMotion(motion);
  Motion out = motion;
  out.fps = target_fps;
  out.frames.clear();
  const int n = motion.num_frames();
  if (n == 0) return out;
  const double frames = std::floor((n - 1) * target_fps / motion.fps + 1e-9) + 1;
  if (!(frames <= kMaxMotionFrames)) {
    throw InputError(motion.source, "resampling",
                     fmt::format("{} frames at {:g} fps give {:g} frames at {:g} fps, more than the allowed {}", n,
                                 motion.fps, frames, target_fps, kMaxMotionFrames));
  }
  const int m = static_cast<int>(frames);
  out.frames.resize(m);
  for (int i = 0; i < m; ++i) {
    // Source position of output frame i, in source frames.
    const double x = i * motion.fps / target_fps;
    int a = static_cast<int>(std::floor(x + 1e-9));
    a = std::min(std::max(a, 0), n - 1);
    const int b = std::min(a + 1, n - 1);
    const double t = std::min(std::max(x - a, 0.0), 1.0);
    const Pose& pa = motion.frames[a];
    const Pose& pb = motion.frames[b];
    Pose& p = out.frames[i];
    if (t < 1e-9 || a == b) {
      p = pa;
      continue;
    }
    p.rotations.resize(pa.rotations.size());
    for (size_t j = 0; j < pa.rotations.size(); ++j) p.rotations[j] = Slerp(pa.rotations[j], pb.rotations[j], t);
    p.root_translation = (1 - t) * pa.root_translation + t * pb.root_translation;
  }
  return out;
}

FrameRange ParseFrameRange(const std::string& spec, const std::string& source) {
  const std::vector<std::string> parts = SplitString(spec, ':');
  auto fail = [&](const std::string& why) {
    throw InputError(source, "'" + spec + "'",
                     why + " (expected a:b:step, a:b, a:, :b, ::step or a; integers, a >= 0, b > a, step >= 1)");
  };
  if (parts.size() > 3) fail("too many ':'");
  auto parse = [&](const std::string& field, int fallback) {
    const std::string t = Trim(field);
    if (t.empty()) return fallback;
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (*end != '\0') fail("'" + t + "' is not an integer");
    if (v < 0) fail("negative frame numbers are not supported");
    if (errno == ERANGE || v > kMaxMotionFrames) {
      fail(fmt::format("'{}' is outside the allowed [0, {}]", t, kMaxMotionFrames));
    }
    return static_cast<int>(v);
  };
  FrameRange r;
  r.begin = parse(parts[0], 0);
  if (parts.size() == 1) {
    if (Trim(parts[0]).empty()) fail("empty range");
    r.end = r.begin + 1;
    return r;
  }
  r.end = parse(parts[1], -1);
  if (parts.size() == 3) r.step = parse(parts[2], 1);
  if (r.step < 1) fail("step must be >= 1");
  if (r.end >= 0 && r.end <= r.begin) fail("the range is empty");
  return r;
}

std::vector<int> FrameIndices(const FrameRange& range, int num_frames, const std::string& source) {
  const int end = range.end < 0 ? num_frames : range.end;
  if (range.step < 1 || range.begin < 0) {
    VBC_THROW_INPUT("{}: frame range {}:{}:{} is invalid (begin >= 0, step >= 1)", source,
                    range.begin, range.end, range.step);
  }
  if (range.begin >= num_frames || end > num_frames || end <= range.begin) {
    VBC_THROW_INPUT("{}: frame range {}:{}:{} does not fit the clip's {} frames", source,
                    range.begin, end, range.step, num_frames);
  }
  std::vector<int> frames;
  for (int f = range.begin; f < end; f += range.step) frames.push_back(f);
  return frames;
}

Motion SelectFrames(const Motion& motion, const FrameRange& range) {
  const std::vector<int> frames = FrameIndices(range, motion.num_frames(), motion.source);
  Motion out = motion;
  out.frames.clear();
  for (int f : frames) out.frames.push_back(motion.frames[f]);
  out.fps = motion.fps / range.step;
  return out;
}

}  // namespace vbc
