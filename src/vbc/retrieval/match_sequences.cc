// Sequence matching (MatchSequences); the candidates and the distances are in retrieval.cc.
#include "vbc/retrieval/retrieval.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "vbc/util/exception.h"

namespace vbc {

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
