#include "vbc/retrieval/retrieval.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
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

float CamDistance(const RetrievalDatabase& db, const Vec3f& center, int view) {
  const float* c = db.views.CameraCenter(view);
  const float dx = center.x() - c[0], dy = center.y() - c[1], dz = center.z() - c[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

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

}  // namespace vbc
