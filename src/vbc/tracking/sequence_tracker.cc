#include "vbc/tracking/sequence_tracker.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "vbc/tracking/flow_targets.h"
#include "vbc/tracking/initialization.h"
#include "vbc/util/timer.h"

namespace vbc {

const char* FrameStatusName(FrameStatus status) {
  switch (status) {
    case FrameStatus::kTracked: return "tracked";
    case FrameStatus::kLimbsSearched: return "limbs_searched";
    case FrameStatus::kInitialized: return "initialized";
    case FrameStatus::kReinitialized: return "reinitialized";
    case FrameStatus::kUnobserved: return "unobserved";
  }
  return "?";
}

namespace {
double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
}  // namespace

std::vector<TrackedFrame> TrackSequence(const FrameTracker& tracker, int num_frames,
                                        const ObservationSource& source,
                                        const std::function<void(const TrackedFrame&)>& on_frame) {
  const TrackerOptions& options = tracker.options();
  std::vector<TrackedFrame> frames;
  frames.reserve(num_frames);
  // The last two tracked parameter vectors (for the prediction) and the last observation.
  std::optional<std::vector<double>> last, before_last;
  std::optional<FrameObservation> last_observation;
  Pose last_pose;
  std::vector<double> recent_iou;  // the last frames' silhouette IoU
  for (int f = 0; f < num_frames; ++f) {
    Timer timer;
    TrackedFrame out;
    out.frame = f;
    FrameObservation observation = source(f);
    out.cameras_used = observation.CamerasSeeing();
    if (out.cameras_used < options.min_cameras) {
      // Not enough to track: report it, hold the last pose, and start afresh afterwards.
      out.status = FrameStatus::kUnobserved;
      out.note = fmt::format("{} of {} cameras see the actor (at least {} needed)", out.cameras_used,
                             observation.masks.size(), options.min_cameras);
      if (last) {
        out.fit.x = *last;
        out.fit.pose = last_pose;
      } else {
        out.fit.x = ParametersFromPose(tracker.parameterization(), tracker.base());
        out.fit.pose = tracker.base();
      }
      last.reset();
      before_last.reset();
      last_observation.reset();
    } else if (!last) {
      out.status = FrameStatus::kInitialized;
      const FrameFit coarse = GlobalSearch(tracker, observation, {}, 2);
      out.fit = tracker.Fit(observation, coarse.x, nullptr, {});
    } else {
      std::vector<double> prediction = *last;
      if (before_last) {
        for (size_t i = 0; i < prediction.size(); ++i) prediction[i] += (*last)[i] - (*before_last)[i];
      }
      const std::vector<PointTarget> flow = FlowTargets(tracker, last_pose, *last_observation, observation);
      out.flow_targets = static_cast<int>(flow.size());
      out.fit = tracker.Fit(observation, prediction, &prediction, flow);
      out.status = FrameStatus::kTracked;
      const double usual = Median(recent_iou);
      if (out.fit.mean_iou < options.limb_search_iou || (recent_iou.size() >= 5 && out.fit.mean_iou < usual - 0.03)) {
        // A limb left where the silhouettes cannot pull it from (inside the body's outline).
        FrameFit refit = tracker.Fit(observation, SearchLimbs(tracker, observation, out.fit.x), &prediction, flow);
        if (refit.mean_iou > out.fit.mean_iou + 1e-4) {
          out.note = fmt::format("silhouette IoU {:.3f}: limbs searched, {:.3f}", out.fit.mean_iou, refit.mean_iou);
          out.fit = std::move(refit);
          out.status = FrameStatus::kLimbsSearched;
        }
      }
      if (out.fit.mean_iou < options.recover_iou) {
        // Lost: search wider, from the previous pose too, and keep what fits best.
        const double lost_iou = out.fit.mean_iou;
        const FrameFit coarse = GlobalSearch(tracker, observation, {*last, prediction}, 2);
        FrameFit refit = tracker.Fit(observation, coarse.x, nullptr, flow);
        if (refit.mean_iou > out.fit.mean_iou) {
          out.fit = std::move(refit);
          out.status = FrameStatus::kReinitialized;
          out.note = fmt::format("silhouette IoU {:.3f} below {:.3f}: re-initialized to {:.3f}", lost_iou,
                                 options.recover_iou, out.fit.mean_iou);
        }
      }
    }
    if (out.status != FrameStatus::kUnobserved) {
      out.confidence = out.fit.mean_iou;
      recent_iou.push_back(out.fit.mean_iou);
      if (recent_iou.size() > 15) recent_iou.erase(recent_iou.begin());
      const bool continuous = out.status == FrameStatus::kTracked || out.status == FrameStatus::kLimbsSearched;
      before_last = continuous ? last : std::nullopt;
      last = out.fit.x;
      last_pose = out.fit.pose;
      last_observation = std::move(observation);
    }
    out.seconds = timer.ElapsedSeconds();
    if (on_frame) on_frame(out);
    frames.push_back(std::move(out));
  }
  return frames;
}

}  // namespace vbc
