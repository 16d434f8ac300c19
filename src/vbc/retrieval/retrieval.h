// Retrieval (Xu et al. 2011, §5; DESIGN.md §4): for every target frame of a query, the database
// frame-views to synthesize it from.
//
// Stages, each a function below:
//   PrepareRetrievalDatabase  per-joint spread sigma_j, distance normalizers, pose groups (the views
//                             of one database frame share its registered skeleton), next/previous
//                             frame links                                              (once per DB)
//   PrepareQueryFeatures      registered joints and camera centre per target frame, facet
//                             visibility of the posed query mesh in the query camera  (per query)
//   FindCandidates            the K frame-views nearest in D = D_skel/n_skel + lambda*D_cam/n_cam,
//                             ranked by the visibility score V                        (§5.1)
//   MatchSequences            sequence-to-sequence matching (§5.2), frame-to-sequence matching of
//                             the rest (§5.3), head sources (§5.4), transition windows, the
//                             best-frame baseline
//
// Definitions (all from the paper, constants in RetrievalOptions):
//   D_skel(a, b) = sqrt(sum_j |S_a^j - S_b^j|^2 / sigma_j^2), registered canonical joints, sigma_j^2
//                  the variance of joint j's registered position over the database frames
//   D_cam(a, b)  = |C_a - C_b|, registered camera centres
//   n_skel, n_cam: the means of D_skel and D_cam over random pairs of database frame-views
//   V(q, d)      = facets visible both in the query view and in the database frame-view
//   E_motion(a, b) = D_skel(a, b) of consecutive frames
//   Lambda(S)    = exp(-alpha_dis*E_dis - alpha_rank*Rank - 1/L), alpha_dis = min over the query
//                  range of 1/E_motion (= 1/max E_motion)
//   theta_vis    = 0.9 * V(q_{J+n}, best(J+n)) * exp(sum_{I=J}^{J+n-1} alpha_mot*E_motion(q_I, q_I+1)),
//                  alpha_mot = alpha_dis/200
// Selection of sequences: candidate chains of length >= min_sequence_length, best Lambda first; a
// chain whose target range overlaps an accepted one is cut to its uncovered stretches, which are
// scored again as sequences of their own (each is itself a candidate sequence) and compete on.
// Every target frame ends with exactly one source.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vbc/body/actor.h"
#include "vbc/body/body_parts.h"
#include "vbc/camera/camera.h"
#include "vbc/database/catalog.h"
#include "vbc/database/registration.h"
#include "vbc/motion/motion.h"
#include "vbc/raster/visibility.h"

namespace vbc {

struct RetrievalOptions {
  double lambda = 2.0;               // weight of D_cam in D (paper: 2)
  int num_candidates = 100;          // K candidates per target frame (paper: 100), >= 1
  int min_sequence_length = 10;      // l, shortest sequence-to-sequence match (paper: 10), >= 1
  double alpha_rank = 1.0 / 200;     // weight of the mean rank in Lambda (paper: 1/200)
  double alpha_mot_divisor = 200;    // alpha_mot = alpha_dis / this (paper: 200), > 0
  double theta_vis_factor = 0.9;     // factor of theta_vis (paper: 0.9), in (0, 1]
  int transition_window = 8;         // frames blended where two sequences meet (paper: 6-10), >= 0
  bool blend_holds = true;           // also blend where frame-to-sequence holds meet sequences or
                                     // each other (an extension; the paper blends sequences only)
  // The head comes from the body's match where its face V is at least this share of the best head
  // source's (0 = always the separate head source of §5.4).
  double head_match_factor = 0.8;
  int best_frame_cameras = 6;        // best-frame baseline: other cameras of the frame (DESIGN §5)
  // Per target frame, the best candidates (by rank) of this many other database frames than the
  // match's, one view each: full-mode synthesis averages their warps with the match's (an
  // extension of the paper), >= 0.
  int alternates = 2;
  // An alternate of the same database sequence as the match, or as another alternate, is at least
  // this many frames from it: a sequence's nearby frames carry nearly the same tracking error
  // (131_01 full, with plain means and the 15-frame filter: 1 frame apart 27.32 dB / tDE 6.52, 10
  // apart 27.35 / 6.51), >= 1.
  int alternate_min_gap = 10;
  int normalization_pairs = 20000;   // random database pairs that estimate n_skel and n_cam
  uint64_t seed = 1;                 // of those pairs
  // Weight of the difference in world facing (normalized by its mean over database pairs) added
  // to D: studio lights are fixed in the world, so a body turned another way is lit differently
  // even when the registered camera matches. An extension of the paper (0 = the paper's D); used
  // when the database provides world facings (LoadRetrievalDatabase does).
  double facing_weight = 1.0;

  // Throws InputError naming the option, the value and the rule.
  void Check() const;
  Json ToJson() const;
};

// The database as retrieval sees it: the per-view arrays plus what is precomputed once.
struct RetrievalDatabase {
  FrameViewArrays views;                  // ordered by (sequence, frame, camera)
  std::vector<SequenceInfo> sequences;    // indexed by position; see sequence_index_of_id
  std::vector<int> sequence_index;        // per view: index into `sequences`
  std::vector<std::string> camera_names;  // by camera index
  std::vector<int> next_view;             // per view: (sequence, frame + 1, camera), or -1
  std::vector<int> prev_view;             // per view: (sequence, frame - 1, camera), or -1
  // Pose groups: consecutive views with the same registered skeleton (one database frame).
  std::vector<int> group_of_view;
  std::vector<int> group_begin;           // size num_groups + 1; views [begin[g], begin[g+1])
  Eigen::MatrixXf scaled_joints;          // 48 x num_groups: registered joints / sigma_j
  Eigen::VectorXf scaled_sq_norms;        // |column|^2
  std::array<float, kNumCanonicalJoints> sigma{};  // sigma_j, metres
  double skel_normalizer = 1;             // n_skel
  double cam_normalizer = 1;              // n_cam
  std::vector<float> group_facing;        // per pose group: world facing angle (radians), or empty
  double facing_normalizer = 1;           // mean facing difference over random pairs (radians)
  int num_facets = 0;
  FacetBitset face_mask;                  // the actor's face facets
  std::vector<int> face_facets;           // sorted
  // Per view the visibility of the face facets alone, compacted (bit i = face_facets[i]):
  // face_words_per_view words each. Head retrieval scores thousands of views per frame on these.
  std::vector<uint64_t> face_visibility;
  int face_words_per_view = 0;
  const uint64_t* FaceVisibility(size_t view) const {
    return face_visibility.data() + view * face_words_per_view;
  }
  std::string source;                     // folder, for messages

  int num_groups() const { return static_cast<int>(group_begin.size()) - 1; }
  size_t size() const { return views.size(); }
};

// Builds the retrieval database from the arrays of a tracked database. `face_facets` are the
// actor's face facets (head retrieval). InputError (naming `source`) when there are no
// frame-views, no visibility, or NaNs.
RetrievalDatabase PrepareRetrievalDatabase(const RetrievalOptions& options, FrameViewArrays views,
                                           std::vector<SequenceInfo> sequences,
                                           std::vector<std::string> camera_names,
                                           const std::vector<int>& face_facets,
                                           const std::string& source);
// Loads a database and prepares it. InputError for an untracked or empty database.
RetrievalDatabase LoadRetrievalDatabase(const RetrievalOptions& options, const Database& database,
                                        const std::vector<int>& face_facets);

// What retrieval needs of the query, per target frame.
struct QueryFeatures {
  std::vector<RegisteredFrame> registered;
  std::vector<float> facing;         // world facing angle of the body (radians), per target frame
  std::vector<FacetBitset> visible;  // facets of the posed query mesh visible in the query camera
  int num_frames() const { return static_cast<int>(registered.size()); }
};

struct QueryTarget {
  Pose pose;      // on the actor's skeleton
  Camera camera;  // target camera
};

// Poses the actor per target frame, registers it and rasterizes its visibility (in parallel).
QueryFeatures PrepareQueryFeatures(const RetrievalOptions& options, const Actor& actor,
                                   const std::vector<QueryTarget>& targets);

struct Candidate {
  int view = -1;        // index into RetrievalDatabase::views
  float distance = 0;   // D
  int visibility = 0;   // V
  int rank = 0;         // 1 = best V
};

// Per target frame the K nearest frame-views in D (exact), sorted by V descending (ties: D
// ascending, then view index), rank 1..K. Parallel over target frames.
std::vector<std::vector<Candidate>> FindCandidates(const RetrievalOptions& options,
                                                   const RetrievalDatabase& db,
                                                   const QueryFeatures& query);

// D of one target frame against every frame-view, computed independently per view (the
// brute-force reference of FindCandidates and the floor of the benchmark).
void BruteForceDistances(const RetrievalOptions& options, const RetrievalDatabase& db,
                         const RegisteredFrame& target, float target_facing,
                         std::vector<float>* distances);

enum class MatchKind { kSequence, kFrame };  // sequence-to-sequence, frame-to-sequence
std::string ToString(MatchKind kind);

struct FrameMatch {
  int view = -1;
  MatchKind kind = MatchKind::kFrame;
  int rank = 0;          // rank among this frame's candidates; 0 = not a candidate
  int visibility = 0;    // V(q, view)
  float distance = 0;    // D(q, view)
  int sequence = -1;     // index into Plan::sequences (kSequence), else -1
  int hold_start = -1;   // kFrame: first target frame of the hold this frame belongs to
};

struct ChosenSequence {
  int first_target = 0, last_target = 0;  // inclusive
  int first_view = -1;                    // database view of first_target
  double log_score = 0;                   // log Lambda
  double e_dis = 0, mean_rank = 0, alpha_dis = 0;
  int length() const { return last_target - first_target + 1; }
};

struct Transition {
  int from_sequence = -1, to_sequence = -1;  // indices into Plan::sequences; -1 = a hold
  int from_hold = -1, to_hold = -1;          // first target frame of a hold side, else -1
  int at = 0;                                // first target frame of to_sequence
  int window_begin = 0, window_end = 0;      // target frames [begin, end) blended
};

struct FrameBlend {
  int transition = -1;      // index into Plan::transitions; -1 = no blending
  int partner_view = -1;    // the other sequence, continued in the database
  float partner_weight = 0; // weight of partner_view; the match has 1 - partner_weight
};

struct HeadSource {
  int view = -1;
  int visibility = 0;        // V on face facets
  int query_face_facets = 0; // face facets visible in the target view
  int hold_start = -1;
};

struct RetrievalPlan {
  std::vector<FrameMatch> matches;               // per target frame
  std::vector<std::vector<int>> other_views;     // per target frame: the match's frame, other
                                                 // cameras, nearest (registered centres) first
  std::vector<HeadSource> heads;                 // per target frame
  std::vector<FrameBlend> blends;                // per target frame
  std::vector<ChosenSequence> sequences;         // ordered by first_target
  std::vector<Transition> transitions;
  std::vector<int> best_frame;                   // per target frame: rank-1 candidate
  std::vector<std::vector<int>> best_frame_others;  // its nearest best_frame_cameras cameras
  // Per target frame: up to `alternates` candidates, best rank first, each of another database
  // frame than the match's and than each other.
  std::vector<std::vector<int>> alternates;

  int NumFrames(MatchKind kind) const;
};

// Sequence-to-sequence, frame-to-sequence, head, transitions and the best-frame baseline.
RetrievalPlan MatchSequences(const RetrievalOptions& options, const RetrievalDatabase& db,
                             const QueryFeatures& query,
                             const std::vector<std::vector<Candidate>>& candidates);

// Helpers shared with tests and the plan writer.
double SkelDistance(const RetrievalDatabase& db, const RegisteredFrame& a, const RegisteredFrame& b);
// D_cam: |center - C_view|, the distance to the registered camera centre of `view`.
float CamDistance(const RetrievalDatabase& db, const Vec3f& center, int view);
// D of one frame-view; target_facing NaN (or a database without facings) leaves out the facing
// term.
double ViewDistance(const RetrievalOptions& options, const RetrievalDatabase& db,
                    const RegisteredFrame& target, int view, float target_facing = NAN);
// The world facings of the database's pose groups (radians) and their normalizer.
void SetGroupFacing(const RetrievalOptions& options, std::vector<float> facing, RetrievalDatabase* db);
int ViewVisibility(const RetrievalDatabase& db, const FacetBitset& target, int view);
// The face facets of a full visibility bitset, compacted as RetrievalDatabase::face_visibility
// into `out` (face_words_per_view words).
void CompactFaceVisibility(const RetrievalDatabase& db, const uint64_t* words, uint64_t* out);

}  // namespace vbc
