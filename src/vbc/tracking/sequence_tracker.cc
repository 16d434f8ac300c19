#include "vbc/tracking/sequence_tracker.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "vbc/tracking/flow_targets.h"
#include "vbc/tracking/initialization.h"
#include "vbc/tracking/surface_colours.h"
#include "vbc/util/timer.h"

namespace vbc {

const char* FrameStatusName(FrameStatus status) {
  switch (status) {
    case FrameStatus::kTracked: return "tracked";
    case FrameStatus::kLimbsSearched: return "limbs_searched";
    case FrameStatus::kInitialized: return "initialized";
    case FrameStatus::kReinitialized: return "reinitialized";
    case FrameStatus::kRevised: return "revised";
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

// What a pass carries from one time step to the next.
struct PassState {
  std::optional<std::vector<double>> last, before_last;  // for the constant-velocity prediction
  std::optional<FrameObservation> last_observation;     // for the optical flow
  Pose last_pose;
  std::vector<double> recent_iou;  // the last frames' silhouette IoU
  double reference_iou = -1;       // the best running median yet (the IoU this capture and
                                   // actor allow), -1 before any observed time step
  SurfaceColours colours;          // the colour term's reference, kept over re-initializations

  void Reset() {
    last.reset();
    before_last.reset();
    last_observation.reset();
  }
  // `frame` becomes the previous time step of the next one, and its colours are followed.
  void Advance(const FrameTracker& tracker, const TrackedFrame& frame, FrameObservation observation) {
    const TrackerOptions& options = tracker.options();
    if (options.colour_weight > 0 && !observation.colour.empty())
      UpdateSurfaceColours(ObserveSurfaceColours(tracker, observation, frame.fit.pose, options.colour_max_change), options.colour_rate,
                           options.colour_max_change, &colours);
    recent_iou.push_back(frame.fit.mean_iou);
    if (recent_iou.size() > 15) recent_iou.erase(recent_iou.begin());
    if (observation.CamerasWithMasks() > 0) reference_iou = std::max(reference_iou, Median(recent_iou));
    const bool continuous = frame.status != FrameStatus::kInitialized && frame.status != FrameStatus::kReinitialized;
    before_last = continuous ? last : std::nullopt;
    last = frame.fit.x;
    last_pose = frame.fit.pose;
    last_observation = std::move(observation);
  }
};

// Not enough cameras: report it and hold the last pose.
TrackedFrame Unobserved(const FrameTracker& tracker, int frame, const FrameObservation& observation,
                        const PassState& state) {
  TrackedFrame out;
  out.frame = frame;
  out.cameras_used = observation.CamerasSeeing();
  out.status = FrameStatus::kUnobserved;
  out.note = fmt::format("{} of {} cameras see the actor (at least {} needed)", out.cameras_used,
                         observation.masks.size(), tracker.options().min_cameras);
  if (state.last) {
    out.fit.x = *state.last;
    out.fit.pose = state.last_pose;
  } else {
    out.fit.x = ParametersFromPose(tracker.parameterization(), tracker.base());
    out.fit.pose = tracker.base();
  }
  return out;
}

// One observed time step, from the pass's previous one (or a global search at its start).
TrackedFrame Step(const FrameTracker& tracker, int frame, const FrameObservation& observation,
                  const PassState& state) {
  const TrackerOptions& options = tracker.options();
  TrackedFrame out;
  out.frame = frame;
  out.cameras_used = observation.CamerasSeeing();
  if (!state.last) {
    out.status = FrameStatus::kInitialized;
    const FrameFit coarse = GlobalSearch(tracker, observation, {}, 2);
    out.fit = tracker.Fit(observation, coarse.x, nullptr, {});
    return out;
  }
  std::vector<double> prediction = *state.last;
  if (state.before_last) {
    for (size_t i = 0; i < prediction.size(); ++i) prediction[i] += (*state.last)[i] - (*state.before_last)[i];
  }
  const std::vector<PointTarget> flow = FlowTargets(tracker, state.last_pose, *state.last_observation, observation);
  out.flow_targets = static_cast<int>(flow.size());
  const SurfaceColours* colours = &state.colours;  // Fit leaves an empty model out
  out.fit = tracker.Fit(observation, prediction, &prediction, flow, 0, FitStage::kAll, colours);
  out.status = FrameStatus::kTracked;
  // The limb search and the recovery judge by silhouettes (without masks mean_iou is the
  // keypoints' agreement, which the keypoint term already optimizes).
  const bool silhouettes = observation.CamerasWithMasks() > 0;
  const double usual = Median(state.recent_iou);
  if (!silhouettes) return out;
  // Thresholds below what this capture and actor allow (a template fitted to a real person's
  // masks explains them less well than the studio's own actor does its renderings).
  const double limb_search_iou = state.reference_iou < 0 ? options.limb_search_iou
                                                         : std::min(options.limb_search_iou, state.reference_iou - options.limb_search_margin);
  const double recover_iou = state.reference_iou < 0 ? options.recover_iou
                                                     : std::min(options.recover_iou, state.reference_iou - options.recover_margin);
  if (out.fit.mean_iou < limb_search_iou || (state.recent_iou.size() >= 5 && out.fit.mean_iou < usual - options.limb_search_drop)) {
    // A limb left where the silhouettes cannot pull it from (inside the body's outline).
    FrameFit refit = tracker.Fit(observation, SearchLimbs(tracker, observation, out.fit.x), &prediction, flow, 0,
                                 FitStage::kAll, colours);
    if (refit.mean_iou > out.fit.mean_iou + 1e-4) {
      out.note = fmt::format("silhouette IoU {:.3f}: limbs searched, {:.3f}", out.fit.mean_iou, refit.mean_iou);
      out.fit = std::move(refit);
      out.status = FrameStatus::kLimbsSearched;
    }
  }
  if (out.fit.mean_iou < recover_iou) {
    // Lost: search wider, from the previous pose too, and keep what fits best.
    const double lost_iou = out.fit.mean_iou;
    const FrameFit coarse = GlobalSearch(tracker, observation, {*state.last, prediction}, 2);
    FrameFit refit = tracker.Fit(observation, coarse.x, nullptr, flow, 0, FitStage::kAll, colours);
    if (refit.mean_iou > out.fit.mean_iou) {
      out.fit = std::move(refit);
      out.status = FrameStatus::kReinitialized;
      out.note = fmt::format("silhouette IoU {:.3f} below {:.3f}: re-initialized to {:.3f}", lost_iou,
                             recover_iou, out.fit.mean_iou);
    }
  }
  return out;
}

// The backward pass's first time step (the forward pass's last, or the last before a gap) has
// no later one to be fitted from: its limbs are searched again, with the colours the forward
// pass has learned, and the better fit kept.
void SearchLastFrameAgain(const FrameTracker& tracker, const FrameObservation& observation,
                          const PassState& state, TrackedFrame* kept) {
  if (observation.CamerasWithMasks() == 0) return;
  FrameFit refit = tracker.Fit(observation, SearchLimbs(tracker, observation, kept->fit.x), nullptr, {}, 0,
                               FitStage::kAll, &state.colours);
  if (refit.mean_iou <= kept->fit.mean_iou + 1e-3) return;
  kept->note = fmt::format("silhouette IoU {:.3f} ({}) -> {:.3f}: limbs searched again at the end of the pass",
                           kept->fit.mean_iou, FrameStatusName(kept->status), refit.mean_iou);
  kept->fit = std::move(refit);
  kept->status = FrameStatus::kRevised;
  kept->confidence = kept->fit.mean_iou;
}

// Whether the backward pass's refit `again` replaces the kept fit of the same time step: it
// explains the silhouettes better, or as well (within revise_iou_tie) and its surface colours
// agree better with what the sequence has shown of the surface. Silhouettes alone leave a
// forearm in front of the body ambiguous, and a first time step's colours, learned from its own
// fit, cannot correct that fit; the appearance model after a whole pass can.
bool Revises(const FrameTracker& tracker, const FrameObservation& observation, const PassState& state,
             const TrackedFrame& kept, const TrackedFrame& again, std::string* why) {
  const TrackerOptions& options = tracker.options();
  if (again.fit.mean_iou > kept.fit.mean_iou + 1e-3) {
    *why = fmt::format("silhouette IoU {:.3f} ({}) -> {:.3f} fitted from the next time step", kept.fit.mean_iou,
                       FrameStatusName(kept.status), again.fit.mean_iou);
    return true;
  }
  if (again.fit.mean_iou < kept.fit.mean_iou - options.revise_iou_tie || state.colours.empty() ||
      observation.CamerasWithMasks() == 0)
    return false;
  const double kept_mismatch = ColourMismatch(tracker, observation, kept.fit.pose, state.colours);
  const double again_mismatch = ColourMismatch(tracker, observation, again.fit.pose, state.colours);
  if (kept_mismatch < 0 || again_mismatch < 0 || again_mismatch > (1 - options.revise_colour_gain) * kept_mismatch)
    return false;
  *why = fmt::format("silhouette IoU {:.3f} ({}) -> {:.3f} fitted from the next time step, colour difference "
                     "{:.4f} -> {:.4f}", kept.fit.mean_iou, FrameStatusName(kept.status), again.fit.mean_iou,
                     kept_mismatch, again_mismatch);
  return true;
}

}  // namespace

std::vector<TrackedFrame> TrackSequence(const FrameTracker& tracker, int num_frames,
                                        const ObservationSource& source,
                                        const std::function<void(const TrackedFrame&)>& on_frame) {
  std::vector<TrackedFrame> frames;
  frames.reserve(num_frames);
  // Forward.
  PassState forward;
  for (int f = 0; f < num_frames; ++f) {
    Timer timer;
    FrameObservation observation = source(f);
    TrackedFrame out;
    if (!tracker.Observes(observation)) {
      out = Unobserved(tracker, f, observation, forward);
      forward.Reset();
    } else {
      out = Step(tracker, f, observation, forward);
      out.confidence = out.fit.mean_iou;
      forward.Advance(tracker, out, std::move(observation));
    }
    out.seconds = timer.ElapsedSeconds();
    if (on_frame) on_frame(out);
    frames.push_back(std::move(out));
  }
  if (!tracker.options().backward_pass) return frames;

  // Backward, from the last time step: each time step fitted again from the one after it, and
  // the better of the two fits kept (a limb a later time step shows plainly carries back to the
  // time steps where the silhouettes left it ambiguous).
  PassState backward;
  backward.colours = forward.colours;  // what the forward pass has seen of the surface
  backward.reference_iou = forward.reference_iou;
  for (int f = num_frames - 1; f >= 0; --f) {
    Timer timer;
    TrackedFrame& kept = frames[f];
    if (kept.status == FrameStatus::kUnobserved) {
      backward.Reset();
    } else if (!backward.last) {
      FrameObservation observation = source(f);
      SearchLastFrameAgain(tracker, observation, backward, &kept);
      backward.Advance(tracker, kept, std::move(observation));
    } else {
      FrameObservation observation = source(f);
      TrackedFrame again = Step(tracker, f, observation, backward);
      if (std::string why; Revises(tracker, observation, backward, kept, again, &why)) {
        again.note = std::move(why);
        again.status = FrameStatus::kRevised;
        again.confidence = again.fit.mean_iou;
        again.seconds = kept.seconds;
        kept = std::move(again);
      }
      backward.Advance(tracker, kept, std::move(observation));
    }
    kept.seconds += timer.ElapsedSeconds();
    if (on_frame) on_frame(kept);
  }
  return frames;
}

}  // namespace vbc
