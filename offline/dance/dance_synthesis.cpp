#include "dance_synthesis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "foot_lock.hpp"
#include "rt/motion/stop_depth.hpp"
#include "offline/motion/motion_db_builder.hpp"
#include "rt/motion/rotation.hpp"
#include "rt/motion/rotation.hpp"
#include "rt/core/error.hpp"

namespace d2m {
namespace {

constexpr int kBins = 5;  // intensity histogram bins over normalised rank [0, 1]

// Ranks of values scaled to [0, 1] (ties share the lower rank): compares intensities of any unit.
std::vector<double> ranks01(const std::vector<double>& v) {
  std::vector<size_t> idx(v.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size(), 0.0);
  for (size_t i = 0; i < idx.size(); ++i) r[idx[i]] = idx.size() > 1 ? static_cast<double>(i) / (idx.size() - 1) : 0.5;
  return r;
}

int bin_of(double r) { return std::clamp(static_cast<int>(r * kBins), 0, kBins - 1); }

double bhattacharyya(const std::array<double, kBins>& p, const std::array<int, kBins>& q) {
  double sp = 0, sq = 0;
  for (int b = 0; b < kBins; ++b) sp += p[b], sq += q[b];
  if (sp <= 0 || sq <= 0) return 0.0;
  double bc = 0;
  for (int b = 0; b < kBins; ++b) bc += std::sqrt(p[b] / sp * q[b] / sq);
  return bc;
}

struct Node {
  int parent;
  DanceStep step;
};

constexpr int kRecent = 16;  // pieces remembered to keep the dance from looping

struct Hyp {
  int clip, key;  // at keyframe `key` of `clip`, on the current beat
  double score;
  int node;       // last step, -1 before the first
  int segment;
  std::array<int, kBins> hist;
  std::array<std::int32_t, kRecent> recent;  // clip * 65536 + keyframe of the last pieces, -1 empty
};

// The pose of clip c at fractional source second `src` (clamped to the clip).
void sample(const MotionDatabase& db, int c, double src, Pose& out, Pose& tmp) { db.pose_at(c, src, out, tmp); }

double smootherstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (x * (6 * x - 15) + 10);  // C2: zero first and second derivatives at both ends
}

// Where a step puts the root: source root heading and floor position mapped onto the world.
struct RootMap {
  double yaw = 0;               // added heading
  Eigen::Vector3d src_anchor;   // source root position at the step's start
  Eigen::Vector3d world_anchor; // where that lands in the world (y unused)
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * (p - src_anchor);
    return {world_anchor.x() + d.x(), p.y(), world_anchor.z() + d.z()};
  }
  Eigen::Quaterniond rotate(const Eigen::Quaterniond& q) const {
    return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY())) * q;
  }
};

}  // namespace

Dance synthesize_dance(const MotionDatabase& db, const MusicAnalysis& music, const DanceOptions& opt) {
  if (db.clips.size() < 2 || db.transitions.empty())
    throw InputError("the motion library is unusable for a dance: it needs at least two clips and connectable transitions (has " +
                     std::to_string(db.clips.size()) + " clips, " + std::to_string(db.transitions.size()) + " transitions)");
  const int root = 0;
  std::mt19937 rng(opt.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Dance dance;
  const std::vector<double>& B = music.beats;
  const double fps = db.clips[0].fps;
  auto kf_s = [&](int c, int k) { return db.clips[static_cast<size_t>(c)].keyframes[static_cast<size_t>(k)] / db.clips[static_cast<size_t>(c)].fps; };
  auto nkeys = [&](int c) { return static_cast<int>(db.clips[static_cast<size_t>(c)].keyframes.size()); };
  auto segment_of = [&](double t) {
    int s = 0;
    for (size_t i = 0; i < music.segments.size(); ++i)
      if (t >= music.segments[i].start_s - 1e-9) s = static_cast<int>(i);
    return s;
  };

  // Motion intensity of every keyframe interval, as a rank over the whole library.
  std::vector<double> all;
  std::vector<size_t> offset(db.clips.size() + 1, 0);
  for (size_t c = 0; c < db.clips.size(); ++c) {
    for (float v : db.clips[c].intensity) all.push_back(v);
    offset[c + 1] = all.size();
  }
  const std::vector<double> motion_rank = ranks01(all);
  auto piece_rank = [&](int c, int k) { return motion_rank[offset[static_cast<size_t>(c)] + static_cast<size_t>(k)]; };

  // How clearly each keyframe is a stop (rt/motion/stop_depth.hpp).
  const StopDepths stops = stop_depths(db);
  const auto& arrive = stops.arrive;
  const auto& leave = stops.leave;

  std::vector<Node> nodes;
  const bool matched = !opt.random_selection && B.size() >= 4;
  if (matched) {
    // Music intensity per beat interval, as a rank over the song, and per segment as a histogram.
    const int n = static_cast<int>(B.size());
    std::vector<double> beat_int(static_cast<size_t>(n - 1), 0.0);
    for (int i = 0; i + 1 < n; ++i) {
      double s = 0;
      int cnt = 0;
      for (size_t f = static_cast<size_t>(B[static_cast<size_t>(i)] / music.intensity_hop_s);
           f < music.intensity_curve.size() && f * music.intensity_hop_s < B[static_cast<size_t>(i) + 1]; ++f)
        s += music.intensity_curve[f], ++cnt;
      beat_int[static_cast<size_t>(i)] = cnt ? s / cnt : -120.0;
    }
    const std::vector<double> music_rank = ranks01(beat_int);
    // Contrast (the paper's future work): where the music's intensity rises sharply, the two beats before
    // the rise ask for the calmest pieces ("holding") and the two after it for the most energetic
    // ("bursting"), instead of following the music's rank there.
    std::vector<double> target_rank = music_rank;
    if (opt.contrast) {
      const int nb = n - 1;
      auto mean_rank = [&](int a, int b) {
        double v = 0;
        for (int k = a; k < b; ++k) v += music_rank[static_cast<size_t>(k)];
        return v / (b - a);
      };
      for (int i = 2; i + 2 <= nb; ++i) {
        if (mean_rank(i, i + 2) - mean_rank(i - 2, i) < opt.contrast_rise) continue;
        for (int k = i - 2; k < i; ++k) target_rank[static_cast<size_t>(k)] = std::min(target_rank[static_cast<size_t>(k)], 0.05);
        for (int k = i; k < i + 2; ++k) target_rank[static_cast<size_t>(k)] = std::max(target_rank[static_cast<size_t>(k)], 0.95);
        dance.contrast_rises.push_back(B[static_cast<size_t>(i)]);
        i += 3;  // one rise, one hold
      }
    }
    std::vector<std::array<double, kBins>> music_hist(std::max<size_t>(1, music.segments.size()));
    for (auto& h : music_hist) h.fill(0.0);
    for (int i = 0; i + 1 < n; ++i) music_hist[static_cast<size_t>(segment_of(B[static_cast<size_t>(i)]))][bin_of(music_rank[static_cast<size_t>(i)])] += 1;

    std::map<std::pair<int, int>, std::vector<const Transition*>> out_of;
    for (const auto& t : db.transitions) out_of[{static_cast<int>(t.from_clip), static_cast<int>(t.from_key)}].push_back(&t);

    std::vector<std::vector<Hyp>> at(static_cast<size_t>(n));
    for (int c = 0; c < static_cast<int>(db.clips.size()); ++c)
      for (int k = 0; k + 1 < nkeys(c); ++k) {
        Hyp h{c, k, opt.jitter * noise(rng), -1, 0, {}, {}};
        h.hist.fill(0);
        h.recent.fill(-1);
        at[0].push_back(h);
      }
    for (int i = 0; i + 1 < n; ++i) {
      auto& hs = at[static_cast<size_t>(i)];
      // One hypothesis per state (the best), then the beam's best.
      std::sort(hs.begin(), hs.end(), [](const Hyp& a, const Hyp& b) { return a.score > b.score; });
      std::vector<Hyp> kept;
      std::map<std::pair<int, int>, bool> seen;
      for (const auto& h : hs) {
        if (seen[{h.clip, h.key}]) continue;
        seen[{h.clip, h.key}] = true;
        kept.push_back(h);
        if (static_cast<int>(kept.size()) >= opt.beam) break;
      }
      for (const Hyp& h : kept) {
        struct Option {
          int clip, from, to;
          const Transition* via;
        };
        std::vector<Option> options;
        if (h.key + 1 < nkeys(h.clip)) options.push_back({h.clip, h.key, h.key + 1, nullptr});
        auto it = out_of.find({h.clip, h.key});
        if (it != out_of.end())
          for (const Transition* t : it->second)
            if (static_cast<int>(t->to_key) + 1 < nkeys(static_cast<int>(t->to_clip)))
              options.push_back({static_cast<int>(t->to_clip), static_cast<int>(t->to_key), static_cast<int>(t->to_key) + 1, t});
        if (options.empty()) {  // a dead end: restart another clip with a heavy penalty (still blended)
          const int c = (h.clip + 1 + static_cast<int>(rng() % (db.clips.size() - 1))) % static_cast<int>(db.clips.size());
          if (nkeys(c) >= 2) options.push_back({c, 0, 1, nullptr});
        }
        const int seg = segment_of(B[static_cast<size_t>(i)]);
        for (const Option& o : options) {
          for (int m = 1; m <= 2 && i + m < n; ++m) {
            const double src = kf_s(o.clip, o.to) - kf_s(o.clip, o.from);
            const double mus = B[static_cast<size_t>(i + m)] - B[static_cast<size_t>(i)];
            const double s = src / mus;
            const bool in_range = s >= opt.min_scale && s <= opt.max_scale;
            double score = h.score - 4.0 * std::abs(std::log(s)) - (in_range ? 0.0 : 3.0) - (m == 2 ? opt.two_beat_penalty : 0.0);
            const bool jump = o.clip != h.clip || o.from != h.key;
            if (o.via) score -= opt.seam_weight * 0.5 * (o.via->pose_cost / db.thresholds.max_pose + o.via->velocity_cost / db.thresholds.max_velocity);
            else if (jump) score -= 10.0;
            double mr = 0;
            for (int b = i; b < i + m; ++b) mr += target_rank[static_cast<size_t>(b)];
            mr /= m;
            const double pr = piece_rank(o.clip, o.from);
            score -= opt.intensity_weight * std::abs(pr - mr);
            if (opt.stop_weight > 0 && i > 0) {
              const double depth = std::min(arrive[static_cast<size_t>(h.clip)][static_cast<size_t>(h.key)],
                                            leave[static_cast<size_t>(o.clip)][static_cast<size_t>(o.from)]);
              score -= opt.stop_weight * std::max(0.0, 1.0 - depth / opt.stop_depth);
            }
            const std::int32_t id = o.clip * 65536 + o.from;
            if (std::find(h.recent.begin(), h.recent.end(), id) != h.recent.end()) score -= opt.repeat_penalty;
            score += opt.jitter * noise(rng);
            Hyp nh{o.clip, o.to, score, 0, seg, h.hist, h.recent};
            std::rotate(nh.recent.begin(), nh.recent.begin() + 1, nh.recent.end());
            nh.recent.back() = id;
            const int next_seg = segment_of(B[static_cast<size_t>(i + m)]);
            nh.hist[bin_of(pr)] += 1;
            if (next_seg != seg || i + m == n - 1) {
              nh.score += opt.bhattacharyya_weight * bhattacharyya(music_hist[static_cast<size_t>(seg)], nh.hist);
              nh.hist.fill(0);
            }
            DanceStep st;
            st.clip = o.clip;
            st.from_key = o.from;
            st.to_key = o.to;
            st.t0 = B[static_cast<size_t>(i)];
            st.t1 = B[static_cast<size_t>(i + m)];
            st.scale = s;
            st.seam = jump;
            st.seam_pose = o.via ? o.via->pose_cost : 0.f;
            st.seam_velocity = o.via ? o.via->velocity_cost : 0.f;
            st.beat_locked = in_range;
            st.segment = seg;
            nodes.push_back({h.node, st});
            nh.node = static_cast<int>(nodes.size()) - 1;
            at[static_cast<size_t>(i + m)].push_back(nh);
          }
        }
      }
      hs.clear();
      hs.shrink_to_fit();
    }
    const auto& last = at[static_cast<size_t>(n - 1)];
    if (last.empty()) throw std::runtime_error("dance search found no path");
    int node = std::max_element(last.begin(), last.end(), [](const Hyp& a, const Hyp& b) { return a.score < b.score; })->node;
    for (; node >= 0; node = nodes[static_cast<size_t>(node)].parent) dance.steps.push_back(nodes[static_cast<size_t>(node)].step);
    std::reverse(dance.steps.begin(), dance.steps.end());
    // The Bhattacharyya coefficient each music segment got.
    dance.segment_bhattacharyya.assign(music_hist.size(), 0.0);
    std::vector<std::array<int, kBins>> got(music_hist.size());
    for (auto& g : got) g.fill(0);
    for (const auto& st : dance.steps) got[static_cast<size_t>(st.segment)][bin_of(piece_rank(st.clip, st.from_key))] += 1;
    for (size_t s = 0; s < music_hist.size(); ++s) dance.segment_bhattacharyya[s] = bhattacharyya(music_hist[s], got[s]);
  } else {
    // The control: per music segment a random clip from a random keyframe at natural speed; a clip that
    // runs out continues in another random one.
    std::vector<double> cuts = {0.0};
    for (size_t s = 1; s < music.segments.size(); ++s) cuts.push_back(music.segments[s].start_s);
    cuts.push_back(music.duration_s);
    for (size_t s = 0; s + 1 < cuts.size(); ++s) {
      double t = cuts[s];
      while (t < cuts[s + 1] - 1e-6) {
        const int c = static_cast<int>(rng() % db.clips.size());
        const int k = static_cast<int>(rng() % std::max(1, nkeys(c) - 1));
        const double src0 = nkeys(c) ? kf_s(c, k) : 0.0;
        const double avail = db.clips[static_cast<size_t>(c)].frames / fps - src0;
        const double len = std::min(cuts[s + 1] - t, std::max(0.5, avail));
        DanceStep st;
        st.clip = c, st.from_key = k, st.to_key = -1, st.t0 = t, st.t1 = t + len, st.scale = 1.0, st.seam = true;
        st.segment = static_cast<int>(s);
        dance.steps.push_back(st);
        t += len;
      }
    }
  }

  // Rendering. Each step maps music time linearly onto source time; lead-in and tail extend the first and
  // last steps at their own speed.
  const int frames = std::max(1, static_cast<int>(std::ceil(music.duration_s * fps)));
  const size_t ns = dance.steps.size();
  std::vector<double> src0(ns), src1(ns);
  for (size_t j = 0; j < ns; ++j) {
    const auto& st = dance.steps[j];
    src0[j] = kf_s(st.clip, st.from_key);
    src1[j] = st.to_key >= 0 ? kf_s(st.clip, st.to_key) : src0[j] + (st.t1 - st.t0);
  }
  auto src_at = [&](size_t j, double t) {
    const auto& st = dance.steps[j];
    const double rate = (src1[j] - src0[j]) / std::max(1e-9, st.t1 - st.t0);
    return src0[j] + (t - st.t0) * rate;
  };
  // Root maps: every step starts where the previous one ended, in heading and floor position.
  std::vector<RootMap> maps(ns);
  Pose p, tmp;
  for (size_t j = 0; j < ns; ++j) {
    const auto& st = dance.steps[j];
    sample(db, st.clip, src0[j], p, tmp);
    maps[j].src_anchor = p.translation[root];
    const double h_src = heading_of(p.rotation[root]);
    if (j == 0) {
      maps[j].yaw = -h_src;
      maps[j].world_anchor = Eigen::Vector3d::Zero();
    } else {
      const auto& prev = dance.steps[j - 1];
      sample(db, prev.clip, src1[j - 1], p, tmp);
      maps[j].world_anchor = maps[j - 1].apply(p.translation[root]);
      maps[j].yaw = maps[j - 1].yaw + heading_of(p.rotation[root]) - h_src;
    }
  }
  auto world_pose = [&](size_t j, double t, Pose& out) {
    sample(db, dance.steps[j].clip, src_at(j, t), out, tmp);
    out.translation[root] = maps[j].apply(out.translation[root]);
    out.rotation[root] = maps[j].rotate(out.rotation[root]);
  };

  MotionClip& m = dance.motion;
  m.name = "dance";
  m.skeleton = db.skeleton;
  m.frame_time = 1.0 / fps;
  m.frames = frames;
  m.values.assign(static_cast<size_t>(frames) * static_cast<size_t>(m.skeleton.channel_count), 0.0);
  // Seams by offset blending: at a seam the incoming piece is rotated and moved onto the outgoing pose,
  // and that offset fades out over the following 2 * blend_s with a quintic (C2) ramp. The pose is
  // continuous, and since the ramp is flat where it starts, the velocity at the seam is the incoming
  // piece's own: a stop pose on the beat stays a stop.
  Pose raw, offset_from;
  std::vector<Eigen::Quaterniond> off_rot(db.skeleton.joints.size(), Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> off_pos(db.skeleton.joints.size(), Eigen::Vector3d::Zero());
  double off_start = -1e9;
  const double fade = 2 * opt.blend_s;
  auto apply_offset = [&](double t, Pose& pose) {
    const double w = 1.0 - smootherstep((t - off_start) / fade);
    if (w <= 0) return;
    for (size_t k = 0; k < pose.rotation.size(); ++k) {
      pose.rotation[k] = Eigen::Quaterniond::Identity().slerp(w, off_rot[k]) * pose.rotation[k];
      pose.translation[k] += w * off_pos[k];
    }
  };
  size_t j = 0;
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    while (j + 1 < ns && t >= dance.steps[j + 1].t0) {
      ++j;
      if (!dance.steps[j].seam) continue;
      const double t0 = dance.steps[j].t0;
      world_pose(j - 1, t0, offset_from);  // the outgoing pose at the seam, with its own offset
      apply_offset(t0, offset_from);
      world_pose(j, t0, raw);
      for (size_t k = 0; k < raw.rotation.size(); ++k) {
        off_rot[k] = align_hemisphere(offset_from.rotation[k] * raw.rotation[k].conjugate(), Eigen::Quaterniond::Identity());
        off_pos[k] = offset_from.translation[k] - raw.translation[k];
      }
      off_start = t0;
    }
    world_pose(j, t, raw);
    apply_offset(t, raw);
    pose_to_channels(m.skeleton, raw, f ? m.frame(f - 1) : nullptr, m.frame(f));
  }
  if (opt.foot_lock) dance.foot_lock = lock_feet(m);
  return dance;
}

std::string dance_report_json(const MotionDatabase& db, const MusicAnalysis& music, const Dance& dance) {
  nlohmann::ordered_json j;
  j["duration_s"] = music.duration_s;
  j["tempo_bpm"] = music.tempo_bpm;
  j["fps"] = 1.0 / dance.motion.frame_time;
  j["segments"] = nlohmann::ordered_json::array();
  for (size_t s = 0; s < std::max<size_t>(1, music.segments.size()); ++s) {
    nlohmann::ordered_json seg;
    if (s < music.segments.size()) {
      seg["label"] = music.segments[s].label;
      seg["start_s"] = music.segments[s].start_s;
      seg["end_s"] = music.segments[s].end_s;
      seg["intensity_db"] = music.segments[s].intensity_db;
    }
    if (s < dance.segment_bhattacharyya.size()) seg["bhattacharyya"] = dance.segment_bhattacharyya[s];
    seg["pieces"] = nlohmann::ordered_json::array();
    for (const auto& st : dance.steps) {
      if (st.segment != static_cast<int>(s)) continue;
      const auto& c = db.clips[static_cast<size_t>(st.clip)];
      const int f0 = c.keyframes[static_cast<size_t>(st.from_key)];
      const int f1 = st.to_key >= 0 ? c.keyframes[static_cast<size_t>(st.to_key)]
                                    : f0 + static_cast<int>(std::lround((st.t1 - st.t0) * c.fps));
      nlohmann::ordered_json piece = {{"clip", c.name},
                                      {"source_frames", {f0, f1}},
                                      {"music_s", {st.t0, st.t1}},
                                      {"scale", st.scale},
                                      {"seam", st.seam},
                                      {"seam_pose_cost", st.seam_pose},
                                      {"seam_velocity_cost", st.seam_velocity},
                                      {"beat_locked", st.beat_locked}};
      if (st.to_key >= 0) piece["keyframe_s"] = st.t1;  // the closing keyframe lands here
      seg["pieces"].push_back(piece);
    }
    j["segments"].push_back(seg);
  }
  j["beats"] = music.beats;
  std::vector<double> keys;
  for (const auto& st : dance.steps)
    if (st.to_key >= 0) keys.push_back(st.t1);
  j["keyframes"] = keys;
  j["contrast_rises_s"] = dance.contrast_rises;  // where a hold before a burst was asked for
  j["foot_lock"] = {{"legs", dance.foot_lock.legs}, {"contacts", dance.foot_lock.contacts},
                    {"mean_correction", dance.foot_lock.mean_correction}};
  return j.dump(1);
}

}  // namespace d2m
