#include "stop_depth.hpp"

#include <algorithm>

namespace d2m {

StopDepths stop_depths(const MotionDatabase& db) {
  std::vector<float> all_w;
  for (const DbClip& clip : db.clips) all_w.insert(all_w.end(), clip.effort.begin(), clip.effort.end());
  float median_w = 1.0f;
  if (!all_w.empty()) {
    std::nth_element(all_w.begin(), all_w.begin() + static_cast<long>(all_w.size() / 2), all_w.end());
    median_w = std::max(1e-6f, all_w[all_w.size() / 2]);
  }
  StopDepths d;
  d.arrive.resize(db.clips.size()), d.leave.resize(db.clips.size());
  for (size_t c = 0; c < db.clips.size(); ++c) {
    const DbClip& clip = db.clips[c];
    const int nk = static_cast<int>(clip.keyframes.size());
    d.arrive[c].assign(static_cast<size_t>(nk), 1e3f);
    d.leave[c].assign(static_cast<size_t>(nk), 1e3f);
    if (clip.effort.empty()) continue;
    const int last = static_cast<int>(clip.effort.size()) - 1;
    auto w = [&](int f) { return clip.effort[static_cast<size_t>(f)]; };
    for (int k = 0; k < nk; ++k) {
      const int f = std::clamp(static_cast<int>(clip.keyframes[static_cast<size_t>(k)]), 0, last);
      const int a = k > 0 ? std::clamp(static_cast<int>(clip.keyframes[static_cast<size_t>(k - 1)]), 0, last) : 0;
      const int b = k + 1 < nk ? std::clamp(static_cast<int>(clip.keyframes[static_cast<size_t>(k + 1)]), 0, last) : last;
      float up_in = 0, up_out = 0;
      for (int g = a; g <= f; ++g) up_in = std::max(up_in, w(g) - w(f));
      for (int g = f; g <= b; ++g) up_out = std::max(up_out, w(g) - w(f));
      d.arrive[c][static_cast<size_t>(k)] = up_in / median_w;
      d.leave[c][static_cast<size_t>(k)] = up_out / median_w;
    }
  }
  return d;
}

}  // namespace d2m
