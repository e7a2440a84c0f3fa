#include "planner.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "rt/core/error.hpp"

namespace d2m {

Planner::Planner(const MotionDatabase& db, const PlannerConfig& c)
    : db_(db), cfg_(c), seq_(db), rng_(c.seed), music_db_(300, 0.0f) {
  // Transitions grouped by their (clip, keyframe) of departure.
  key_base_.assign(db.clips.size() + 1, 0);
  for (size_t ci = 0; ci < db.clips.size(); ++ci) key_base_[ci + 1] = key_base_[ci] + db.clips[ci].keyframes.size();
  std::vector<size_t> count(key_base_.back() + 1, 0);
  for (const Transition& t : db.transitions) ++count[key_base_[t.from_clip] + t.from_key];
  trans_begin_.assign(key_base_.back() + 1, 0);
  std::partial_sum(count.begin(), count.end() - 1, trans_begin_.begin() + 1);
  // Intensity ranks of every piece across the library.
  std::vector<std::pair<float, std::pair<size_t, size_t>>> all;
  piece_rank_.resize(db.clips.size());
  for (size_t ci = 0; ci < db.clips.size(); ++ci) {
    piece_rank_[ci].assign(db.clips[ci].keyframes.size(), 0.5f);
    for (size_t k = 0; k < db.clips[ci].intensity.size(); ++k) all.push_back({db.clips[ci].intensity[k], {ci, k}});
  }
  std::sort(all.begin(), all.end());
  for (size_t ci = 0; ci < db.clips.size(); ++ci)
    if (db.clips[ci].keyframes.size() >= 2) usable_.push_back(static_cast<int>(ci));
  if (usable_.empty()) throw InputError("the motion library is unusable live: no clip has two keyframes");
  for (size_t i = 0; i < all.size(); ++i)
    piece_rank_[all[i].second.first][all[i].second.second] = all.size() > 1 ? static_cast<float>(i) / static_cast<float>(all.size() - 1) : 0.5f;
  stops_ = stop_depths(db);  // see rt/motion/stop_depth.hpp
}

double Planner::keyframe_s(int c, int k) const {
  const DbClip& clip = db_.clips[static_cast<size_t>(c)];
  return clip.keyframes[static_cast<size_t>(k)] / clip.fps;
}

double Planner::nearest_grid(double t) const {
  return beat_t_ + std::round((t - beat_t_) / period_) * period_;
}

void Planner::on_beat(double t, double bpm, double /*confidence*/) {
  if (bpm <= 0) return;
  beat_t_ = t;
  period_ = 60.0 / bpm;
  have_grid_ = true;
  last_beat_seen_ = t;
}

void Planner::on_intensity(double /*t*/, double db) {
  music_db_[music_n_ % music_db_.size()] = static_cast<float>(db);
  ++music_n_;
  const size_t n = std::min(music_n_, music_db_.size());
  size_t below = 0;
  for (size_t i = 0; i < n; ++i) below += music_db_[i] < db;
  music_rank_ = n > 1 ? static_cast<double>(below) / static_cast<double>(n - 1) : 0.5;
}

void Planner::snap_to_grid(double now) {
  auto& ps = seq_.pieces();
  for (size_t i = 0; i < ps.size(); ++i) {
    if (!ps[i].beat_locked || ps[i].t1 <= now + 0.005) continue;
    const double g = nearest_grid(ps[i].t1);
    if (g > now + 0.005 && std::abs(g - ps[i].t1) < 0.4 * period_) seq_.retime_end(i, g);
  }
}

void Planner::update(double now) {
  const bool lock = locked(now);
  auto& ps = seq_.pieces();
  if (!ps.empty()) {
    const bool tempo_moved = lock && planned_locked_ && planned_period_ > 0 &&
                             std::abs(period_ / planned_period_ - 1.0) > cfg_.replan_tempo_change;
    if (lock != planned_locked_ || tempo_moved) {
      seq_.truncate_after(0);
      ++replans_;
      planned_locked_ = lock;
      planned_period_ = period_;
    }
    if (lock) snap_to_grid(now);
  } else {
    planned_locked_ = lock;
    planned_period_ = period_;
  }
  extend(now);
}

int Planner::options_from(const MotionPiece& last, Option* opts) const {
  int n = 0;
  const DbClip& lc = db_.clips[static_cast<size_t>(last.clip)];
  if (static_cast<size_t>(last.to_key) + 1 < lc.keyframes.size()) opts[n++] = {last.clip, last.to_key, false, 0.0f};
  const size_t kb = key_base_[static_cast<size_t>(last.clip)] + static_cast<size_t>(last.to_key);
  for (size_t i = trans_begin_[kb]; i < trans_begin_[kb + 1] && n < kMaxOptions; ++i) {
    const Transition& tr = db_.transitions[i];
    if (tr.to_key + 1 >= db_.clips[tr.to_clip].keyframes.size()) continue;
    const float sc = 0.5f * (tr.pose_cost / db_.thresholds.max_pose + tr.velocity_cost / db_.thresholds.max_velocity);
    opts[n++] = {static_cast<int>(tr.to_clip), static_cast<int>(tr.to_key), true, sc};
  }
  return n;
}

double Planner::place(const Option& op, const MotionPiece& last, double T, bool lock, double noise, MotionPiece& best) const {
  const double src0 = keyframe_s(op.clip, op.key), src1 = keyframe_s(op.clip, op.key + 1);
  const double d = src1 - src0;
  const double rank = piece_rank_[static_cast<size_t>(op.clip)][static_cast<size_t>(op.key)];
  const std::int64_t id = op.clip * 65536LL + op.key;
  const double repeat = std::count(recent_.begin(), recent_.end(), id) * cfg_.repeat_penalty;
  const double base = cfg_.seam_weight * op.seam_cost + repeat + noise;
  MotionPiece p;
  p.clip = op.clip, p.from_key = op.key, p.to_key = op.key + 1, p.src0 = src0, p.src1 = src1, p.seam = op.seam;
  p.intensity = db_.clips[static_cast<size_t>(op.clip)].intensity[static_cast<size_t>(op.key)];
  if (!lock) {
    best = p, best.t0 = T, best.t1 = T + d / cfg_.idle_scale;
    return base + 4.0 * rank;  // idle: the calmest way on
  }
  double best_cost = 1e300;
  // The first grid beat far enough after T for this piece, then up to three more.
  double g = nearest_grid(T);
  while (g < T + 0.3 * period_) g += period_;
  const double music_cost = cfg_.intensity_weight * std::abs(rank - music_rank_);
  // Shallow stops: out of the keyframe this piece leaves (the join on the beat just reached, if that
  // was a beat) and into the keyframe it ends on (the beat it is fitted to).
  auto shallow = [&](float depth) { return std::max(0.0, 1.0 - depth / cfg_.stop_depth); };
  const double stop_cost = cfg_.stop_weight * ((last.beat_locked ? shallow(stops_.leave[static_cast<size_t>(op.clip)][static_cast<size_t>(op.key)]) : 0.0) +
                                               shallow(stops_.arrive[static_cast<size_t>(op.clip)][static_cast<size_t>(op.key + 1)]));
  for (int m = 0; m < 4; ++m, g += period_) {
    const double s = d / (g - T);
    const bool in_range = s >= cfg_.min_scale && s <= cfg_.max_scale;
    const bool fallback = !in_range && s >= cfg_.fallback_min && s <= cfg_.fallback_max;
    if (!in_range && !fallback) continue;
    const double cost = base + music_cost + stop_cost + std::abs(std::log(s)) * 4.0 + m * cfg_.extra_beat_penalty + (fallback ? cfg_.fallback_penalty : 0.0);
    if (cost < best_cost) {
      best_cost = cost, best = p, best.t0 = T, best.t1 = g;
      best.beat_locked = true, best.warp_fallback = fallback;
    }
  }
  // Nothing fits the beat: natural speed, not locked (heavily penalised).
  const double cost = base + music_cost + 20.0;
  if (cost < best_cost) best_cost = cost, best = p, best.t0 = T, best.t1 = T + d;
  return best_cost;
}

void Planner::extend(double now) {
  std::uniform_real_distribution<double> jitter(0.0, cfg_.jitter);
  const bool lock = locked(now);
  if (seq_.empty()) {
    // Start on the calmest piece of a random clip.
    const int c = usable_[rng_() % usable_.size()];
    const DbClip& clip = db_.clips[static_cast<size_t>(c)];
    int best = 0;
    for (size_t k = 0; k + 1 < clip.keyframes.size(); ++k)
      if (piece_rank_[static_cast<size_t>(c)][k] < piece_rank_[static_cast<size_t>(c)][static_cast<size_t>(best)]) best = static_cast<int>(k);
    MotionPiece p;
    p.clip = c, p.from_key = best, p.to_key = best + 1;
    p.src0 = keyframe_s(c, best), p.src1 = keyframe_s(c, best + 1);
    p.t0 = now, p.t1 = now + (p.src1 - p.src0) / cfg_.idle_scale;
    seq_.append(p);
  }
  while (seq_.planned_until() < now + cfg_.lookahead_s) {
    const MotionPiece last = seq_.back();
    const double T = seq_.planned_until();
    int n = options_from(last, opts_.data());
    if (n == 0) {
      // A dead end with no way out: jump to the calmest start of another clip (the seam blend hides it).
      opts_[0] = {usable_[rng_() % usable_.size()], 0, true, 2.0f};
      n = 1;
    }
    // Each way on is judged with the best piece that could follow it (a two-step look-ahead): a piece
    // that fits this beat but leads where nothing fits the next is not worth it.
    double best_cost = 1e300;
    MotionPiece best, second;
    for (int o = 0; o < n; ++o) {
      MotionPiece p;
      double cost = place(opts_[static_cast<size_t>(o)], last, T, lock, jitter(rng_), p);
      if (lock && cfg_.lookahead_weight > 0) {
        const int n2 = options_from(p, opts2_.data());
        double next = n2 ? 1e300 : 10.0;  // a dead end costs a jump
        for (int o2 = 0; o2 < n2; ++o2) next = std::min(next, place(opts2_[static_cast<size_t>(o2)], p, p.t1, lock, 0.0, second));
        cost += cfg_.lookahead_weight * next;
      }
      if (cost < best_cost) best_cost = cost, best = p;
    }
    seq_.append(best);
    recent_.push_back(best.clip * 65536LL + best.from_key);
    if (recent_.size() > 16) recent_.erase(recent_.begin());
  }
}

}  // namespace d2m
