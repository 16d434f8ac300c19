#include "vbc/retrieval/retrieval.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <queue>
#include <random>

#include "vbc/body/skinning.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

namespace {

constexpr int kJointDims = kNumCanonicalJoints * 3;

// Target frames per GEMM batch in FindCandidates.
constexpr int kQueryBatch = 64;

bool FiniteFloats(const float* p, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) return false;
  }
  return true;
}

// Registered joints of a target frame, scaled by 1/sigma_j (a column of scaled_joints).
Eigen::Matrix<float, kJointDims, 1> ScaledJoints(const RetrievalDatabase& db,
                                                 const RegisteredFrame& frame) {
  Eigen::Matrix<float, kJointDims, 1> x;
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    x.segment<3>(3 * j) = frame.joints[j] / db.sigma[j];
  }
  return x;
}

// |a - b| wrapped to [0, pi].
float AngleDifference(float a, float b) {
  float d = std::fmod(std::abs(a - b), 2 * static_cast<float>(M_PI));
  return d > static_cast<float>(M_PI) ? 2 * static_cast<float>(M_PI) - d : d;
}

float CamDistance(const RetrievalDatabase& db, const Vec3f& center, int view) {
  const float* c = db.views.CameraCenter(view);
  const float dx = center.x() - c[0], dy = center.y() - c[1], dz = center.z() - c[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

// ---- Options -------------------------------------------------------------------------------

void RetrievalOptions::Check() const {
  if (!(lambda >= 0) || !std::isfinite(lambda)) VBC_THROW_INPUT("--lambda {} must be >= 0", lambda);
  if (num_candidates < 1) VBC_THROW_INPUT("--candidates {} must be >= 1", num_candidates);
  if (min_sequence_length < 1)
    VBC_THROW_INPUT("--min-length {} must be >= 1", min_sequence_length);
  if (!(alpha_rank >= 0) || !std::isfinite(alpha_rank))
    VBC_THROW_INPUT("--alpha-rank {} must be >= 0", alpha_rank);
  if (!(alpha_mot_divisor > 0) || !std::isfinite(alpha_mot_divisor))
    VBC_THROW_INPUT("alpha_mot_divisor {} must be > 0", alpha_mot_divisor);
  if (!(theta_vis_factor > 0 && theta_vis_factor <= 1))
    VBC_THROW_INPUT("--theta-vis {} must be in (0, 1]", theta_vis_factor);
  if (transition_window < 0)
    VBC_THROW_INPUT("--transition-window {} must be >= 0", transition_window);
  if (best_frame_cameras < 0)
    VBC_THROW_INPUT("best_frame_cameras {} must be >= 0", best_frame_cameras);
  if (alternates < 0) VBC_THROW_INPUT("--alternates {} must be >= 0", alternates);
  if (alternate_min_gap < 1) VBC_THROW_INPUT("--alternate-gap {} must be >= 1", alternate_min_gap);
  if (!(facing_weight >= 0) || !std::isfinite(facing_weight))
    VBC_THROW_INPUT("--facing-weight {} must be >= 0", facing_weight);
  if (!(head_match_factor >= 0 && head_match_factor <= 1))
    VBC_THROW_INPUT("--head-match {} must be in [0, 1]", head_match_factor);
  if (normalization_pairs < 1)
    VBC_THROW_INPUT("normalization_pairs {} must be >= 1", normalization_pairs);
}

Json RetrievalOptions::ToJson() const {
  return {{"lambda", lambda},
          {"num_candidates", num_candidates},
          {"min_sequence_length", min_sequence_length},
          {"alpha_rank", alpha_rank},
          {"alpha_mot_divisor", alpha_mot_divisor},
          {"theta_vis_factor", theta_vis_factor},
          {"transition_window", transition_window},
          {"blend_holds", blend_holds},
          {"head_match_factor", head_match_factor},
          {"best_frame_cameras", best_frame_cameras},
          {"alternates", alternates},
          {"alternate_min_gap", alternate_min_gap},
          {"normalization_pairs", normalization_pairs},
          {"facing_weight", facing_weight},
          {"seed", seed}};
}

std::string ToString(MatchKind kind) {
  return kind == MatchKind::kSequence ? "sequence_to_sequence" : "frame_to_sequence";
}

int RetrievalPlan::NumFrames(MatchKind kind) const {
  return static_cast<int>(std::count_if(matches.begin(), matches.end(),
                                        [&](const FrameMatch& m) { return m.kind == kind; }));
}

// ---- Database ------------------------------------------------------------------------------

RetrievalDatabase PrepareRetrievalDatabase(const RetrievalOptions& options, FrameViewArrays views,
                                           std::vector<SequenceInfo> sequences,
                                           std::vector<std::string> camera_names,
                                           const std::vector<int>& face_facets,
                                           const std::string& source) {
  options.Check();
  RetrievalDatabase db;
  db.source = source;
  const size_t n = views.size();
  if (n == 0) throw InputError(source, "", "the database has no frames (nothing to retrieve from)");
  if (views.num_facets <= 0 || views.words_per_view <= 0)
    throw InputError(source, "", "the database stores no facet visibility (needed for ranking)");
  if (!FiniteFloats(views.joints.data(), views.joints.size()) ||
      !FiniteFloats(views.camera_centers.data(), views.camera_centers.size()))
    throw InputError(source, "", "registered joints or camera centres are not finite");
  db.num_facets = views.num_facets;
  db.face_mask = FacetBitsetFromList(views.num_facets, face_facets);
  db.face_facets = db.face_mask.ToList();

  // Sequence index per view (ids are database ids).
  std::vector<int> index_of_id;
  for (size_t s = 0; s < sequences.size(); ++s) {
    const int id = sequences[s].id;
    VBC_CHECK_GE(id, 0);
    if (id >= static_cast<int>(index_of_id.size())) index_of_id.resize(id + 1, -1);
    index_of_id[id] = static_cast<int>(s);
  }
  db.sequence_index.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int id = views.sequence_ids[i];
    if (id < 0 || id >= static_cast<int>(index_of_id.size()) || index_of_id[id] < 0)
      throw InputError(source, "", fmt::format("frame-view {} names unknown sequence id {}", i, id));
    db.sequence_index[i] = index_of_id[id];
  }
  for (size_t i = 0; i < n; ++i) {
    if (views.cameras[i] < 0 || views.cameras[i] >= static_cast<int>(camera_names.size()))
      throw InputError(source, "", fmt::format("frame-view {} names unknown camera {}", i,
                                               views.cameras[i]));
  }

  // Next / previous frame of the same sequence and camera. Views are ordered by (sequence, frame,
  // camera), so (sequence, frame + 1, camera) is found by a binary search.
  auto key_less = [&](size_t i, int seq, int frame, int cam) {
    return std::tie(views.sequence_ids[i], views.frames[i], views.cameras[i]) <
           std::tie(seq, frame, cam);
  };
  for (size_t i = 1; i < n; ++i) {
    if (!key_less(i - 1, views.sequence_ids[i], views.frames[i], views.cameras[i]))
      throw InputError(source, "", "frame-views are not ordered by (sequence, frame, camera)");
  }
  auto find = [&](int seq, int frame, int cam) -> int {
    size_t lo = 0, hi = n;
    while (lo < hi) {
      const size_t mid = (lo + hi) / 2;
      if (key_less(mid, seq, frame, cam)) lo = mid + 1; else hi = mid;
    }
    if (lo < n && views.sequence_ids[lo] == seq && views.frames[lo] == frame &&
        views.cameras[lo] == cam)
      return static_cast<int>(lo);
    return -1;
  };
  db.next_view.assign(n, -1);
  db.prev_view.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const int next = find(views.sequence_ids[i], views.frames[i] + 1, views.cameras[i]);
    db.next_view[i] = next;
    if (next >= 0) db.prev_view[next] = static_cast<int>(i);
  }

  // Pose groups: consecutive views of one frame with identical registered joints.
  db.group_of_view.resize(n);
  db.group_begin.push_back(0);
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const bool same_frame =
          views.sequence_ids[i] == views.sequence_ids[i - 1] && views.frames[i] == views.frames[i - 1];
      const bool same_joints =
          std::memcmp(views.Joints(i), views.Joints(i - 1), sizeof(float) * kJointDims) == 0;
      if (!same_frame || !same_joints) db.group_begin.push_back(static_cast<int>(i));
    }
    db.group_of_view[i] = static_cast<int>(db.group_begin.size()) - 1;
  }
  db.group_begin.push_back(static_cast<int>(n));
  const int groups = db.num_groups();

  // sigma_j^2: variance of joint j's registered position over the database frames (groups).
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int g = 0; g < groups; ++g) {
      mean += Eigen::Map<const Eigen::Vector3f>(views.Joints(db.group_begin[g]) + 3 * j).cast<double>();
    }
    mean /= groups;
    double var = 0;
    for (int g = 0; g < groups; ++g) {
      var += (Eigen::Map<const Eigen::Vector3f>(views.Joints(db.group_begin[g]) + 3 * j).cast<double>() -
              mean)
                 .squaredNorm();
    }
    var /= groups;
    // A joint that never moves (e.g. the registered root) gets a floor of 1 cm so it neither
    // divides by zero nor dominates.
    db.sigma[j] = static_cast<float>(std::sqrt(std::max(var, 1e-4)));
  }
  db.scaled_joints.resize(kJointDims, groups);
  for (int g = 0; g < groups; ++g) {
    const float* joints = views.Joints(db.group_begin[g]);
    for (int j = 0; j < kNumCanonicalJoints; ++j) {
      for (int k = 0; k < 3; ++k) db.scaled_joints(3 * j + k, g) = joints[3 * j + k] / db.sigma[j];
    }
  }
  db.scaled_sq_norms = db.scaled_joints.colwise().squaredNorm().transpose();

  // Normalizers: means over random pairs of frame-views (deterministic).
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, n - 1);
  double skel_sum = 0, cam_sum = 0;
  for (int p = 0; p < options.normalization_pairs; ++p) {
    const size_t a = pick(rng), b = pick(rng);
    skel_sum += (db.scaled_joints.col(db.group_of_view[a]) - db.scaled_joints.col(db.group_of_view[b]))
                    .norm();
    const Eigen::Map<const Eigen::Vector3f> ca(views.CameraCenter(a)), cb(views.CameraCenter(b));
    cam_sum += (ca - cb).norm();
  }
  db.skel_normalizer = std::max(skel_sum / options.normalization_pairs, 1e-6);
  db.cam_normalizer = std::max(cam_sum / options.normalization_pairs, 1e-6);

  db.views = std::move(views);
  db.face_words_per_view = (static_cast<int>(db.face_facets.size()) + 63) / 64;
  db.face_visibility.resize(n * db.face_words_per_view);
  ParallelForRange(static_cast<int64_t>(n), 1024, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      CompactFaceVisibility(db, db.views.Visibility(i), db.face_visibility.data() + i * db.face_words_per_view);
    }
  });
  db.sequences = std::move(sequences);
  db.camera_names = std::move(camera_names);
  return db;
}

void SetGroupFacing(const RetrievalOptions& options, std::vector<float> facing, RetrievalDatabase* db) {
  VBC_CHECK_EQ(static_cast<int>(facing.size()), db->num_groups());
  db->group_facing = std::move(facing);
  std::mt19937_64 rng(options.seed + 1);
  std::uniform_int_distribution<int> pick(0, db->num_groups() - 1);
  double sum = 0;
  for (int p = 0; p < options.normalization_pairs; ++p) {
    sum += AngleDifference(db->group_facing[pick(rng)], db->group_facing[pick(rng)]);
  }
  // All frames facing one way: any turn is then unlike the database; normalize by pi/2.
  const double mean = sum / options.normalization_pairs;
  db->facing_normalizer = mean > 1e-3 ? mean : M_PI / 2;
}

RetrievalDatabase LoadRetrievalDatabase(const RetrievalOptions& options, const Database& database,
                                        const std::vector<int>& face_facets) {
  const std::string source = database.folder().string();
  if (!database.tracked())
    throw InputError(source, "",
                     "the database has no tracked poses (an untracked import); retrieval needs the "
                     "tracked skeleton of every frame");
  if (database.TotalFrameViewCount() == 0)
    throw InputError(source, "", "the database has no frames (nothing to retrieve from)");
  std::vector<std::string> names;
  for (const Camera& c : database.Cameras()) names.push_back(c.name);
  RetrievalDatabase db = PrepareRetrievalDatabase(options, database.LoadAllFrameViews(), database.Sequences(),
                                                  std::move(names), face_facets, source);
  // World facing of every database frame, from its tracked joints.
  std::vector<float> facing(db.num_groups());
  for (int g = 0; g < db.num_groups(); ++g) {
    const int v = db.group_begin[g];
    const std::optional<FramePose> pose =
        database.LoadFramePose(db.views.sequence_ids[v], db.views.frames[v], PoseKind::kTracked);
    if (!pose) throw InputError(source, "", fmt::format("frame {} of sequence id {} has no tracked pose",
                                                         db.views.frames[v], db.views.sequence_ids[v]));
    CanonicalJointPositions joints;
    for (int j = 0; j < kNumCanonicalJoints; ++j) joints[j] = pose->joints_in_world[j].cast<double>();
    const Vec3d forward = BodyFacingInWorld(joints);
    facing[g] = static_cast<float>(std::atan2(forward.x(), forward.z()));
  }
  SetGroupFacing(options, std::move(facing), &db);
  return db;
}

// ---- Query ---------------------------------------------------------------------------------

QueryFeatures PrepareQueryFeatures(const RetrievalOptions& options, const Actor& actor,
                                   const std::vector<QueryTarget>& targets) {
  options.Check();
  QueryFeatures q;
  const int n = static_cast<int>(targets.size());
  q.registered.resize(n);
  q.visible.resize(n);
  q.facing.resize(n);
  ParallelFor(n, [&](int64_t i) {
    const QueryTarget& t = targets[i];
    const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, t.pose);
    CanonicalJointPositions joints;
    for (int c = 0; c < kNumCanonicalJoints; ++c) joints[c] = world[actor.canonical_joints[c]].translation();
    q.registered[i] = RegisterFrame(joints, t.camera.CenterInWorld());
    const Vec3d forward = BodyFacingInWorld(joints);
    q.facing[i] = static_cast<float>(std::atan2(forward.x(), forward.z()));
    std::vector<Vec3f> positions;
    SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, t.pose),
             &positions, nullptr);
    RasterOptions raster;
    raster.compute_labels = false;
    raster.compute_coverage = false;
    RasterBuffers buffers;
    Rasterize(raster, t.camera, positions, actor.mesh.faces, {}, &buffers);
    ComputeVisibleFacets(VisibilityOptions{}, buffers, actor.mesh.num_faces(), &q.visible[i]);
  });
  return q;
}

// ---- Distances -----------------------------------------------------------------------------

double SkelDistance(const RetrievalDatabase& db, const RegisteredFrame& a, const RegisteredFrame& b) {
  return (ScaledJoints(db, a) - ScaledJoints(db, b)).cast<double>().norm();
}

double FacingTerm(const RetrievalOptions& options, const RetrievalDatabase& db, float target_facing, int group) {
  if (db.group_facing.empty() || !std::isfinite(target_facing) || options.facing_weight == 0) return 0;
  return options.facing_weight * AngleDifference(target_facing, db.group_facing[group]) / db.facing_normalizer;
}

double ViewDistance(const RetrievalOptions& options, const RetrievalDatabase& db,
                    const RegisteredFrame& target, int view, float target_facing) {
  const double skel =
      (ScaledJoints(db, target) - db.scaled_joints.col(db.group_of_view[view])).cast<double>().norm();
  return skel / db.skel_normalizer + options.lambda * CamDistance(db, target.camera_center, view) / db.cam_normalizer +
         FacingTerm(options, db, target_facing, db.group_of_view[view]);
}

int ViewVisibility(const RetrievalDatabase& db, const FacetBitset& target, int view) {
  VBC_CHECK_EQ(target.num_facets, db.num_facets);
  return CountCommonWords(target.words.data(), db.views.Visibility(view), db.views.words_per_view);
}

void CompactFaceVisibility(const RetrievalDatabase& db, const uint64_t* words, uint64_t* out) {
  std::fill(out, out + db.face_words_per_view, uint64_t{0});
  for (size_t i = 0; i < db.face_facets.size(); ++i) {
    const int f = db.face_facets[i];
    if ((words[f >> 6] >> (f & 63)) & 1) out[i >> 6] |= uint64_t{1} << (i & 63);
  }
}

void BruteForceDistances(const RetrievalOptions& options, const RetrievalDatabase& db,
                         const RegisteredFrame& target, float target_facing,
                         std::vector<float>* distances) {
  const double lambda = options.lambda;
  const size_t n = db.size();
  distances->resize(n);
  std::array<float, kJointDims> q;
  std::array<float, kJointDims> inv_sigma_sq;
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    for (int k = 0; k < 3; ++k) {
      q[3 * j + k] = target.joints[j][k];
      inv_sigma_sq[3 * j + k] = 1.0f / (db.sigma[j] * db.sigma[j]);
    }
  }
  const float skel_scale = static_cast<float>(1.0 / db.skel_normalizer);
  const float cam_scale = static_cast<float>(lambda / db.cam_normalizer);
  for (size_t i = 0; i < n; ++i) {
    const float* s = db.views.Joints(i);
    float sum = 0;
    for (int k = 0; k < kJointDims; ++k) {
      const float d = q[k] - s[k];
      sum += d * d * inv_sigma_sq[k];
    }
    (*distances)[i] = std::sqrt(sum) * skel_scale +
                      CamDistance(db, target.camera_center, static_cast<int>(i)) * cam_scale +
                      static_cast<float>(FacingTerm(options, db, target_facing, db.group_of_view[i]));
  }
}

// ---- Candidates ----------------------------------------------------------------------------

namespace {

struct Scored {
  float distance;
  int view;
  bool operator<(const Scored& o) const {
    return distance < o.distance || (distance == o.distance && view < o.view);
  }
};

// The K nearest views of one target frame, given D_skel/n_skel of every pose group.
void NearestViews(const RetrievalOptions& options, const RetrievalDatabase& db,
                  const RegisteredFrame& target, const float* group_skel, int k,
                  std::vector<Scored>* scratch_groups, std::vector<Scored>* out) {
  const int groups = db.num_groups();
  const float cam_scale = static_cast<float>(options.lambda / db.cam_normalizer);
  auto add_group = [&](int g, float skel, std::vector<Scored>* list) {
    for (int v = db.group_begin[g]; v < db.group_begin[g + 1]; ++v) {
      list->push_back({skel + cam_scale * CamDistance(db, target.camera_center, v), v});
    }
  };
  // 1. The k groups nearest in D_skel give k or more views; the k-th best D among them bounds the
  //    k-th best D overall (D >= D_skel/n_skel), so only groups under that bound need a look.
  std::vector<Scored>& by_skel = *scratch_groups;
  by_skel.resize(groups);
  for (int g = 0; g < groups; ++g) by_skel[g] = {group_skel[g], g};
  const int seed_groups = std::min(k, groups);
  std::nth_element(by_skel.begin(), by_skel.begin() + (seed_groups - 1), by_skel.end());
  out->clear();
  for (int i = 0; i < seed_groups; ++i) add_group(by_skel[i].view, by_skel[i].distance, out);
  float bound = std::numeric_limits<float>::infinity();
  if (static_cast<int>(out->size()) >= k) {
    std::nth_element(out->begin(), out->begin() + (k - 1), out->end());
    bound = (*out)[k - 1].distance;
  }
  // 2. Every other group whose D_skel alone is within the bound.
  for (int i = seed_groups; i < groups; ++i) {
    if (by_skel[i].distance <= bound) add_group(by_skel[i].view, by_skel[i].distance, out);
  }
  const int keep = std::min<int>(k, static_cast<int>(out->size()));
  std::nth_element(out->begin(), out->begin() + (keep - 1), out->end());
  out->resize(keep);
}

}  // namespace

std::vector<std::vector<Candidate>> FindCandidates(const RetrievalOptions& options,
                                                   const RetrievalDatabase& db,
                                                   const QueryFeatures& query) {
  options.Check();
  const int n = query.num_frames();
  for (int i = 0; i < n; ++i) {
    if (query.visible[i].num_facets != db.num_facets)
      throw InputError(db.source, "",
                       fmt::format("the query mesh has {} facets, the database's actor {}: "
                                   "retrieve with the actor the database was captured with",
                                   query.visible[i].num_facets, db.num_facets));
    if (!FiniteFloats(query.registered[i].joints[0].data(), 3 * kNumCanonicalJoints) ||
        !query.registered[i].camera_center.allFinite())
      throw InputError(db.source, "", fmt::format("target frame {}: pose or camera is not finite", i));
  }
  std::vector<std::vector<Candidate>> result(n);
  const int groups = db.num_groups();
  const int num_batches = (n + kQueryBatch - 1) / kQueryBatch;
  struct Scratch {
    Eigen::MatrixXf q, dots;
    std::vector<Scored> groups, views;
  };
  ThreadLocal<Scratch> scratch;
  ParallelFor(num_batches, [&](int64_t batch) {
    Scratch& s = scratch.local();
    const int begin = static_cast<int>(batch) * kQueryBatch;
    const int count = std::min(kQueryBatch, n - begin);
    s.q.resize(kJointDims, count);
    for (int i = 0; i < count; ++i) s.q.col(i) = ScaledJoints(db, query.registered[begin + i]);
    // |x - q|^2 = |x|^2 + |q|^2 - 2 x.q for all groups at once (GEMM).
    s.dots.noalias() = db.scaled_joints.transpose() * s.q;  // groups x count
    const float skel_scale = static_cast<float>(1.0 / db.skel_normalizer);
    for (int i = 0; i < count; ++i) {
      const int t = begin + i;
      const float q_sq = s.q.col(i).squaredNorm();
      float* col = s.dots.col(i).data();
      for (int g = 0; g < groups; ++g) {
        col[g] = std::sqrt(std::max(0.0f, db.scaled_sq_norms[g] + q_sq - 2 * col[g])) * skel_scale;
      }
      // The facing term is per pose group too: it joins D_skel in the bound (both are >= 0).
      const float facing = t < static_cast<int>(query.facing.size()) ? query.facing[t] : NAN;
      if (!db.group_facing.empty() && std::isfinite(facing) && options.facing_weight > 0) {
        for (int g = 0; g < groups; ++g) col[g] += static_cast<float>(FacingTerm(options, db, facing, g));
      }
      NearestViews(options, db, query.registered[t], col, options.num_candidates, &s.groups, &s.views);
      std::vector<Candidate>& out = result[t];
      out.resize(s.views.size());
      for (size_t c = 0; c < s.views.size(); ++c) {
        out[c].view = s.views[c].view;
        out[c].distance = s.views[c].distance;
        out[c].visibility = ViewVisibility(db, query.visible[t], s.views[c].view);
      }
      std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) {
        if (a.visibility != b.visibility) return a.visibility > b.visibility;
        if (a.distance != b.distance) return a.distance < b.distance;
        return a.view < b.view;
      });
      for (size_t c = 0; c < out.size(); ++c) out[c].rank = static_cast<int>(c) + 1;
    }
  });
  return result;
}

// ---- Matching ------------------------------------------------------------------------------

namespace {

float QueryFacing(const QueryFeatures& query, int t) {
  return t < static_cast<int>(query.facing.size()) ? query.facing[t] : NAN;
}

// E_motion between consecutive target frames: e[i] = D_skel(q_i, q_{i+1}).
std::vector<double> QueryMotionEnergy(const RetrievalDatabase& db, const QueryFeatures& query) {
  std::vector<double> e(std::max(0, query.num_frames() - 1));
  for (size_t i = 0; i < e.size(); ++i) e[i] = SkelDistance(db, query.registered[i], query.registered[i + 1]);
  return e;
}

double ViewMotionEnergy(const RetrievalDatabase& db, int a, int b) {
  return (db.scaled_joints.col(db.group_of_view[a]) - db.scaled_joints.col(db.group_of_view[b]))
      .cast<double>()
      .norm();
}

// alpha_dis over target frames [first, last]: 1 / max E_motion(q_I, q_I+1), I in [first, last).
double AlphaDis(const std::vector<double>& energy, int first, int last) {
  double max_e = 0;
  for (int i = first; i < last; ++i) max_e = std::max(max_e, energy[i]);
  return 1.0 / std::max(max_e, 1e-6);
}

// A candidate sequence: a run of linked candidates over target frames [first, last].
struct Chain {
  int first = 0;
  std::vector<int> views;  // per target frame
  std::vector<int> ranks;
};

struct Piece {
  double log_score;
  int chain;
  int begin, end;  // offsets into the chain, inclusive
  double e_dis, mean_rank, alpha_dis;
};

struct PieceOrder {
  const std::vector<Chain>* chains;
  // std::priority_queue pops the largest: best score, then longer, then earlier, then lower view.
  bool operator()(const Piece& a, const Piece& b) const {
    if (a.log_score != b.log_score) return a.log_score < b.log_score;
    if (a.end - a.begin != b.end - b.begin) return a.end - a.begin < b.end - b.begin;
    const int ta = (*chains)[a.chain].first + a.begin, tb = (*chains)[b.chain].first + b.begin;
    if (ta != tb) return ta > tb;
    return (*chains)[a.chain].views[a.begin] > (*chains)[b.chain].views[b.begin];
  }
};

Piece ScorePiece(const RetrievalOptions& options, const RetrievalDatabase& db,
                 const std::vector<double>& query_energy, const std::vector<Chain>& chains, int chain,
                 int begin, int end) {
  const Chain& c = chains[chain];
  Piece p{0, chain, begin, end, 0, 0, 0};
  double db_motion = 0, query_motion = 0, rank_sum = 0;
  for (int i = begin; i <= end; ++i) {
    rank_sum += c.ranks[i];
    if (i < end) {
      db_motion += ViewMotionEnergy(db, c.views[i], c.views[i + 1]);
      query_motion += query_energy[c.first + i];
    }
  }
  const int length = end - begin + 1;
  p.e_dis = std::abs(db_motion - query_motion);
  p.mean_rank = rank_sum / length;
  p.alpha_dis = AlphaDis(query_energy, c.first + begin, c.first + end);
  p.log_score = -p.alpha_dis * p.e_dis - options.alpha_rank * p.mean_rank - 1.0 / length;
  return p;
}

// Candidate chains: candidate d of frame I links to candidate next(d) of frame I+1.
std::vector<Chain> BuildChains(const RetrievalDatabase& db,
                               const std::vector<std::vector<Candidate>>& candidates) {
  const int n = static_cast<int>(candidates.size());
  std::vector<Chain> chains;
  // Per frame: candidate views sorted, to find a successor by binary search.
  std::vector<std::vector<std::pair<int, int>>> sorted(n);  // (view, rank)
  for (int t = 0; t < n; ++t) {
    for (const Candidate& c : candidates[t]) sorted[t].push_back({c.view, c.rank});
    std::sort(sorted[t].begin(), sorted[t].end());
  }
  auto lookup = [&](int t, int view) -> int {  // rank, or 0
    if (view < 0 || t >= n) return 0;
    auto it = std::lower_bound(sorted[t].begin(), sorted[t].end(), std::make_pair(view, 0));
    return it != sorted[t].end() && it->first == view ? it->second : 0;
  };
  for (int t = 0; t < n; ++t) {
    for (const auto& [view, rank] : sorted[t]) {
      // A chain starts where the candidate has no linked predecessor.
      if (t > 0 && lookup(t - 1, db.prev_view[view]) > 0) continue;
      Chain c;
      c.first = t;
      c.views.push_back(view);
      c.ranks.push_back(rank);
      for (int u = t + 1; u < n; ++u) {
        const int next = db.next_view[c.views.back()];
        const int r = lookup(u, next);
        if (r == 0) break;
        c.views.push_back(next);
        c.ranks.push_back(r);
      }
      chains.push_back(std::move(c));
    }
  }
  return chains;
}

// Rank of `view` among the candidates of a frame (0 when absent).
int RankOf(const std::vector<Candidate>& candidates, int view) {
  for (const Candidate& c : candidates) {
    if (c.view == view) return c.rank;
  }
  return 0;
}

// Holds one source over consecutive frames [first, last] while score(t, held) >= theta_vis
// (§5.3); best(t) and score(t, view) are given. Writes the chosen view per frame into `out`.
template <typename BestFn, typename ScoreFn, typename EmitFn>
void HoldSources(const RetrievalOptions& options, const std::vector<double>& query_energy, int first,
                 int last, double alpha_mot, const BestFn& best, const ScoreFn& score,
                 const EmitFn& emit) {
  int t = first;
  while (t <= last) {
    const int start = t;
    const int held = best(start);
    emit(start, held, start);
    double accumulated = 0;
    for (t = start + 1; t <= last; ++t) {
      accumulated += alpha_mot * query_energy[t - 1];
      const int current_best = best(t);
      const double theta =
          options.theta_vis_factor * score(t, current_best) * std::exp(accumulated);
      if (score(t, held) < theta) break;
      emit(t, held, start);
    }
  }
}

}  // namespace

RetrievalPlan MatchSequences(const RetrievalOptions& options, const RetrievalDatabase& db,
                             const QueryFeatures& query,
                             const std::vector<std::vector<Candidate>>& candidates) {
  options.Check();
  const int n = query.num_frames();
  VBC_CHECK_EQ(static_cast<int>(candidates.size()), n);
  for (int t = 0; t < n; ++t) {
    if (candidates[t].empty()) throw InputError(db.source, "", fmt::format("target frame {} has no candidates", t));
  }
  RetrievalPlan plan;
  plan.matches.resize(n);
  plan.blends.resize(n);
  const std::vector<double> energy = QueryMotionEnergy(db, query);

  // ---- Sequence-to-sequence (§5.2).
  const std::vector<Chain> chains = BuildChains(db, candidates);
  std::priority_queue<Piece, std::vector<Piece>, PieceOrder> queue(PieceOrder{&chains});
  const int min_length = options.min_sequence_length;
  for (int c = 0; c < static_cast<int>(chains.size()); ++c) {
    const int length = static_cast<int>(chains[c].views.size());
    if (length >= min_length) queue.push(ScorePiece(options, db, energy, chains, c, 0, length - 1));
  }
  std::vector<int> covered(n, -1);
  std::vector<Piece> accepted;
  while (!queue.empty()) {
    const Piece p = queue.top();
    queue.pop();
    const Chain& c = chains[p.chain];
    bool free = true;
    for (int i = p.begin; i <= p.end && free; ++i) free = covered[c.first + i] < 0;
    if (free) {
      for (int i = p.begin; i <= p.end; ++i) covered[c.first + i] = static_cast<int>(accepted.size());
      accepted.push_back(p);
      continue;
    }
    // Cut to the uncovered stretches; those long enough compete again with their own score.
    int i = p.begin;
    while (i <= p.end) {
      while (i <= p.end && covered[c.first + i] >= 0) ++i;
      const int run_begin = i;
      while (i <= p.end && covered[c.first + i] < 0) ++i;
      if (i - run_begin >= min_length)
        queue.push(ScorePiece(options, db, energy, chains, p.chain, run_begin, i - 1));
    }
  }
  std::sort(accepted.begin(), accepted.end(), [&](const Piece& a, const Piece& b) {
    return chains[a.chain].first + a.begin < chains[b.chain].first + b.begin;
  });
  for (const Piece& p : accepted) {
    const Chain& c = chains[p.chain];
    ChosenSequence s;
    s.first_target = c.first + p.begin;
    s.last_target = c.first + p.end;
    s.first_view = c.views[p.begin];
    s.log_score = p.log_score;
    s.e_dis = p.e_dis;
    s.mean_rank = p.mean_rank;
    s.alpha_dis = p.alpha_dis;
    const int index = static_cast<int>(plan.sequences.size());
    plan.sequences.push_back(s);
    for (int i = p.begin; i <= p.end; ++i) {
      FrameMatch& m = plan.matches[c.first + i];
      m.view = c.views[i];
      m.kind = MatchKind::kSequence;
      m.rank = c.ranks[i];
      m.sequence = index;
    }
  }

  // ---- Frame-to-sequence for the rest (§5.3).
  auto best = [&](int t) { return candidates[t].front().view; };
  auto score = [&](int t, int view) { return static_cast<double>(ViewVisibility(db, query.visible[t], view)); };
  for (int t = 0; t < n;) {
    if (plan.matches[t].view >= 0) {
      ++t;
      continue;
    }
    const int u1 = t;
    while (t < n && plan.matches[t].view < 0) ++t;
    const int u2 = t - 1;
    const double alpha_mot = AlphaDis(energy, u1, u2) / options.alpha_mot_divisor;
    HoldSources(options, energy, u1, u2, alpha_mot, best, score, [&](int frame, int view, int start) {
      FrameMatch& m = plan.matches[frame];
      m.view = view;
      m.kind = MatchKind::kFrame;
      m.rank = RankOf(candidates[frame], view);
      m.hold_start = start;
    });
  }
  for (int t = 0; t < n; ++t) {
    FrameMatch& m = plan.matches[t];
    m.visibility = ViewVisibility(db, query.visible[t], m.view);
    m.distance = static_cast<float>(ViewDistance(options, db, query.registered[t], m.view, QueryFacing(query, t)));
  }

  // ---- Other cameras of the matched frame, nearest registered camera centre first.
  auto others_of = [&](int t, int view, int limit) {
    const int g = db.group_of_view[view];
    std::vector<std::pair<float, int>> list;
    for (int v = db.group_begin[g]; v < db.group_begin[g + 1]; ++v) {
      if (v != view) list.push_back({CamDistance(db, query.registered[t].camera_center, v), v});
    }
    std::sort(list.begin(), list.end());
    std::vector<int> out;
    for (const auto& [d, v] : list) {
      if (limit >= 0 && static_cast<int>(out.size()) >= limit) break;
      out.push_back(v);
    }
    return out;
  };
  plan.other_views.resize(n);
  plan.best_frame.resize(n);
  plan.best_frame_others.resize(n);
  for (int t = 0; t < n; ++t) {
    plan.other_views[t] = others_of(t, plan.matches[t].view, -1);
    plan.best_frame[t] = candidates[t].front().view;
    plan.best_frame_others[t] = others_of(t, plan.best_frame[t], options.best_frame_cameras);
  }

  // ---- Alternates: the best-ranked candidates of other database frames, apart in time from the
  // match's and from each other's when of the same sequence.
  plan.alternates.assign(n, {});
  for (int t = 0; t < n; ++t) {
    std::vector<int> chosen = {plan.matches[t].view};
    for (const Candidate& c : candidates[t]) {
      if (static_cast<int>(plan.alternates[t].size()) >= options.alternates) break;
      bool near = false;
      for (int v : chosen) {
        near |= db.sequence_index[v] == db.sequence_index[c.view] &&
                std::abs(db.views.frames[v] - db.views.frames[c.view]) < options.alternate_min_gap;
      }
      if (near) continue;
      chosen.push_back(c.view);
      plan.alternates[t].push_back(c.view);
    }
  }

  // ---- Head (§5.4): the most visible face facets, held by the same rule. Searched among the
  // candidates' database frames seen by every camera: the body's candidates are chosen for the whole
  // body, and another camera of the same pose often sees the face far better.
  plan.heads.resize(n);
  std::vector<int> best_head(n);
  std::vector<int> query_face(n);
  std::vector<std::vector<uint64_t>> query_face_words(n);
  for (int t = 0; t < n; ++t) {
    query_face_words[t].resize(db.face_words_per_view);
    CompactFaceVisibility(db, query.visible[t].words.data(), query_face_words[t].data());
  }
  auto face_score = [&](int t, int view) {
    return CountCommonWords(query_face_words[t].data(), db.FaceVisibility(view), db.face_words_per_view);
  };
  std::vector<int> seen_group;
  for (int t = 0; t < n; ++t) {
    query_face[t] = CountCommonWords(query.visible[t].words.data(), db.face_mask.words.data(),
                                     db.views.words_per_view);
    int best_view = candidates[t].front().view, best_v = -1;
    seen_group.clear();
    for (const Candidate& c : candidates[t]) {  // in rank order: ties keep the better rank
      const int g = db.group_of_view[c.view];
      if (std::find(seen_group.begin(), seen_group.end(), g) != seen_group.end()) continue;
      seen_group.push_back(g);
      // The candidate itself first, then the other cameras of its frame.
      for (int k = -1; k < db.group_begin[g + 1] - db.group_begin[g]; ++k) {
        const int view = k < 0 ? c.view : db.group_begin[g] + k;
        if (k >= 0 && view == c.view) continue;
        const int v = face_score(t, view);
        if (v > best_v) best_v = v, best_view = view;
      }
    }
    best_head[t] = best_view;
  }
  if (n > 0) {
    const double alpha_mot = AlphaDis(energy, 0, n - 1) / options.alpha_mot_divisor;
    HoldSources(
        options, energy, 0, n - 1, alpha_mot, [&](int t) { return best_head[t]; },
        [&](int t, int view) { return static_cast<double>(face_score(t, view)); },
        [&](int frame, int view, int start) {
          plan.heads[frame] = {view, face_score(frame, view), query_face[frame], start};
        });
    // Where the body's own match shows nearly as much of the face, the head comes from it too:
    // no seam between two sources, and no head flicker where the face is barely visible.
    if (options.head_match_factor > 0) {
      for (int t = 0; t < n; ++t) {
        const int match_v = face_score(t, plan.matches[t].view);
        if (match_v >= options.head_match_factor * plan.heads[t].visibility) {
          plan.heads[t] = {plan.matches[t].view, match_v, query_face[t], t};
        }
      }
    }
  }

  // ---- Transition windows where two runs meet: chosen sequences (the paper), and with
  // blend_holds also frame-to-sequence holds. Each side of a meeting point is continued into the
  // other's frames: a sequence along its database sequence, a hold by its held frame. A window
  // takes at most half of either run, so windows never overlap.
  struct Run {
    int first, last;
    int sequence;  // index into plan.sequences, or -1 for a hold
  };
  std::vector<Run> runs;
  for (int t = 0; t < n; ++t) {
    const FrameMatch& m = plan.matches[t];
    const bool starts = t == 0 || (m.kind == MatchKind::kSequence ? m.sequence != plan.matches[t - 1].sequence
                                                                   : m.hold_start == t);
    if (starts) runs.push_back({t, t, m.kind == MatchKind::kSequence ? m.sequence : -1});
    runs.back().last = t;
  }
  const int half = options.transition_window / 2;
  for (size_t r = 0; r + 1 < runs.size() && options.transition_window > 0; ++r) {
    const Run& a = runs[r];
    const Run& b = runs[r + 1];
    if (!options.blend_holds && (a.sequence < 0 || b.sequence < 0)) continue;
    const int at = b.first;
    const int len_a = a.last - a.first + 1, len_b = b.last - b.first + 1;
    // The view of run a continued k >= 1 frames past its end, of run b k frames before its start.
    auto continue_a = [&](int k) {
      int v = plan.matches[a.last].view;
      if (a.sequence < 0) return v;
      for (int i = 0; i < k && v >= 0; ++i) v = db.next_view[v];
      return v;
    };
    auto continue_b = [&](int k) {
      int v = plan.matches[b.first].view;
      if (b.sequence < 0) return v;
      for (int i = 0; i < k && v >= 0; ++i) v = db.prev_view[v];
      return v;
    };
    int forward = 0;  // frames after the meeting point where a's continuation exists
    while (forward < half && forward < len_b / 2 && continue_a(forward + 1) >= 0)
      ++forward;
    int backward = 0;  // frames before it where b's continuation exists
    while (backward < options.transition_window - half && backward < len_a / 2 && continue_b(backward + 1) >= 0)
      ++backward;
    if (forward + backward == 0) continue;
    Transition tr;
    tr.from_sequence = a.sequence;
    tr.to_sequence = b.sequence;
    tr.from_hold = a.sequence < 0 ? a.first : -1;
    tr.to_hold = b.sequence < 0 ? b.first : -1;
    tr.at = at;
    tr.window_begin = at - backward;
    tr.window_end = at + forward;
    const int index = static_cast<int>(plan.transitions.size());
    plan.transitions.push_back(tr);
    const int width = tr.window_end - tr.window_begin;
    for (int t = tr.window_begin; t < tr.window_end; ++t) {
      // Weight of the later run rises linearly across the window.
      const float w_to = (t - tr.window_begin + 0.5f) / width;
      FrameBlend& blend = plan.blends[t];
      blend.transition = index;
      if (t < at) {  // the match is from a; the partner is b continued backwards
        blend.partner_view = continue_b(at - t);
        blend.partner_weight = w_to;
      } else {  // the match is from b; the partner is a continued forwards
        blend.partner_view = continue_a(t - at + 1);
        blend.partner_weight = 1 - w_to;
      }
    }
  }
  return plan;
}

}  // namespace vbc
