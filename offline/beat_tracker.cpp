#include "beat_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "rt/audio_file.hpp"
#include "rt/complex_onset.hpp"
#include "rt/halfband.hpp"
#include "rt/onset.hpp"
#include "rt/smoothing.hpp"

namespace d2m {

OnsetCurve onset_curve_of_samples_source(const std::function<size_t(float*, size_t)>& next_block, const ConstantQConfig& cfg,
                                         double input_rate) {
  if (input_rate <= 0) input_rate = cfg.sample_rate;
  const int factor = std::abs(input_rate - 2 * cfg.sample_rate) < 1e-6 ? 2 : 1;
  if (factor == 1 && std::abs(input_rate - cfg.sample_rate) > 1e-6)
    throw std::invalid_argument("onset curve: input rate must be the CQT's rate or twice it");
  ConstantQ cq(cfg);
  OnsetDetector od(cq.bins());
  ComplexOnset csd(2 * factor * cfg.hop, factor * cfg.hop);
  HalfbandDecimator half;
  std::vector<float> csd_raw;
  OnsetCurve out;
  out.frame_rate = cfg.sample_rate / cfg.hop;
  // X frame i (the i-th push) is centred at hop*(i+1) - fft/2 samples. The i-th push returns D for
  // frame i-1, from X(i-1) and X(i): the onset lies half a hop after frame i-1's centre. Pushes 0 and 1
  // return nothing, so stored value j belongs to frame j+1. At twice the rate, the decimator delays
  // the CQT's input by 31 input samples.
  const double decimator_delay_s = factor == 2 ? (HalfbandDecimator::kTaps - 1) / 2.0 / input_rate : 0.0;
  out.time_offset = (2.5 * cfg.hop - cq.latency_samples()) / cfg.sample_rate - decimator_delay_s;
  std::vector<float> block(static_cast<size_t>(factor * cfg.hop)), hop(static_cast<size_t>(cfg.hop)), mags(static_cast<size_t>(cq.bins()));
  LowBandOnset low_band(cfg);
  double ss = 0;
  size_t total = 0;
  long pushes = 0;
  auto push = [&] {
    csd_raw.push_back(csd.process(block.data()));
    if (factor == 2) half.process(block.data(), block.size(), hop.data());
    else std::copy(block.begin(), block.end(), hop.begin());
    cq.process(hop.data(), mags.data());
    const float d = od.push(mags.data());
    // The low band's flux from X(i-1) to X(i) marks the same instant as D(i-1): between the two frames.
    const float low = low_band.push(mags.data());
    if (pushes++ >= 2) out.d.push_back(d), out.low.push_back(low);
  };
  for (;;) {
    const size_t n = next_block(block.data(), block.size());
    if (n == 0) break;
    std::fill(block.begin() + static_cast<long>(n), block.end(), 0.0f);
    for (size_t i = 0; i < n; ++i) ss += double(block[i]) * block[i];
    total += n;
    push();
  }
  // Flush with silence until the last real sample has passed the window centre.
  std::fill(block.begin(), block.end(), 0.0f);
  for (int i = 0; i < cq.latency_samples() / cfg.hop + 1; ++i) push();
  // The complex difference of push i describes the frame centred at block * (i + 1) - window / 2 input
  // samples; resample it onto D's frame times. Its response to an onset peaks later than the frame
  // centre (the prediction from the two frames before stays wrong for a frame or two). Calibrated on
  // sound, not on note-on times: on click tracks beats came out 9 ms late, so it is read 9 ms earlier.
  // (On the rendered reference songs, whose sampled instruments speak about 12 ms after the note-on that
  // the ground truth gives, beats then read about 12 ms late, as the data's README expects.)
  constexpr double kCsdLag = 0.009;
  out.csd.resize(out.d.size());
  for (size_t j = 0; j < out.d.size() && !csd_raw.empty(); ++j) {
    const double t = out.time_offset + decimator_delay_s + static_cast<double>(j) / out.frame_rate + kCsdLag;
    const double x = (t * input_rate + csd.latency_samples()) / (factor * cfg.hop) - 1.0;
    const auto a = static_cast<size_t>(std::clamp(std::floor(x), 0.0, static_cast<double>(csd_raw.size() - 1)));
    const size_t b = std::min(csd_raw.size() - 1, a + 1);
    const double u = std::clamp(x - static_cast<double>(a), 0.0, 1.0);
    out.csd[j] = static_cast<float>((1 - u) * csd_raw[a] + u * csd_raw[b]);
  }
  out.rms = total ? std::sqrt(ss / static_cast<double>(total)) : 0.0;
  out.duration_s = static_cast<double>(total) / input_rate;
  return out;
}

namespace {

// Subtracts a moving average and keeps the positive part: onsets above their surroundings.
std::vector<double> normalise(const std::vector<float>& d, double frame_rate, double half_s = 0.25) {
  const int n = static_cast<int>(d.size());
  const int half = std::max(1, static_cast<int>(half_s * frame_rate));
  std::vector<double> prefix(static_cast<size_t>(n) + 1, 0.0);
  for (int i = 0; i < n; ++i) prefix[static_cast<size_t>(i) + 1] = prefix[static_cast<size_t>(i)] + d[static_cast<size_t>(i)];
  std::vector<double> o(static_cast<size_t>(n));
  double ss = 0;
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - half), b = std::min(n, i + half + 1);
    const double mean = (prefix[static_cast<size_t>(b)] - prefix[static_cast<size_t>(a)]) / (b - a);
    o[static_cast<size_t>(i)] = std::max(0.0, d[static_cast<size_t>(i)] - mean);
    ss += o[static_cast<size_t>(i)] * o[static_cast<size_t>(i)];
  }
  const double sd = std::sqrt(ss / std::max(1, n));
  if (sd > 0)
    for (auto& v : o) v /= sd;
  return o;
}

// Onset evidence around a fraction of the way from each beat to the next, averaged over the song.
double evidence_at_phase(const std::vector<int>& beats, const std::vector<double>& o, double phase) {
  double sum = 0;
  int count = 0;
  const int n = static_cast<int>(o.size());
  for (size_t i = 0; i + 1 < beats.size(); ++i) {
    const int c = static_cast<int>(std::lround(beats[i] + phase * (beats[i + 1] - beats[i])));
    double best = 0;
    for (int t = std::max(0, c - 2); t <= std::min(n - 1, c + 2); ++t) best = std::max(best, o[static_cast<size_t>(t)]);
    sum += best, ++count;
  }
  return count ? sum / count : 0.0;
}

}  // namespace

// Swing: played long-short, the off-beat eighth falls two thirds of the way to the next beat, and in
// swung accompaniment (boogie-woogie, stride) it is often louder than the beat, so the tracker can take
// it for the beat. Seen from such a grid, the true beats fall a third of the way along and nothing falls
// at two thirds or a half; on the true grid it is the other way round. When the evidence at a third
// exceeds that at a half and at two thirds by `ratio` (and is a real onset), every beat moves a third of
// its interval later. On the reference clips the swung one (boogi_marabi, tracked on its off-beats) scored 4.7 and no other
// clip above 0.8, so 2 has margin both ways.
void swing_phase_check(std::vector<int>& beats, const std::vector<double>& o, double ratio) {
  if (beats.size() < 8 || ratio <= 0) return;
  const double third = evidence_at_phase(beats, o, 1.0 / 3), half = evidence_at_phase(beats, o, 0.5),
               two_thirds = evidence_at_phase(beats, o, 2.0 / 3);
  // (A third's evidence must also be a real onset, a quarter of the beats' at least: on a bare click
  // track all three are nil. Written so that no evidence at all moves nothing.)
  if (!(third > ratio * std::max(half, two_thirds)) || !(third > 0.25 * evidence_at_phase(beats, o, 0.0))) return;
  const int n = static_cast<int>(o.size());
  std::vector<int> shifted(beats.size());
  for (size_t i = 0; i < beats.size(); ++i) {
    const int interval = i + 1 < beats.size() ? beats[i + 1] - beats[i] : beats[i] - beats[i - 1];
    shifted[i] = std::min(n - 1, beats[i] + static_cast<int>(std::lround(interval / 3.0)));
  }
  beats = std::move(shifted);
}

// Off-beat accents: when hi-hats, guitars or chords hit between the beats harder than anything on them,
// the tracker takes the off-beats. The kick drum and the bass still play on the beat in most music, so
// when the low band's onsets (C2-B2) halfway between the tracked beats outweigh those on them by `ratio`,
// every beat moves half a period later. On the reference clips the one tracked on its off-beats with a
// kick on the beat (modern_motion) scored 1.75, correctly tracked clips at most 1.17 (no_work_song), so
// 1.5 has margin both ways. (metal_madness, also on its off-beats, scored 1.34: at 1.3 it would be
// caught too, mean F 0.873 instead of 0.847, but with too thin a margin to the clip at 1.17 to trust.)
void low_phase_check(std::vector<int>& beats, const std::vector<double>& low, double ratio) {
  if (beats.size() < 8 || ratio <= 0) return;
  const double on = evidence_at_phase(beats, low, 0.0), half = evidence_at_phase(beats, low, 0.5);
  if (!(half > ratio * on)) return;  // a silent low band (every figure nil) moves nothing
  const int n = static_cast<int>(low.size());
  for (size_t i = 0; i < beats.size(); ++i) {
    const int interval = i + 1 < beats.size() ? beats[i + 1] - beats[i] : beats[i] - beats[i - 1];
    beats[i] = std::min(n - 1, beats[i] + static_cast<int>(std::lround(interval / 2.0)));
  }
}

ConstantQConfig beat_cq_config() { return onset_cq_config(); }

OnsetCurve onset_curve_of_file(const std::string& path, const ConstantQConfig& cq) {
  AudioFileReader r(path, 2 * cq.sample_rate);
  return onset_curve_of_samples_source([&](float* out, size_t n) { return r.read(out, n); }, cq, 2 * cq.sample_rate);
}

OnsetCurve onset_curve_of_samples(const std::vector<float>& s, const ConstantQConfig& cq) {
  size_t pos = 0;
  return onset_curve_of_samples_source(
      [&](float* out, size_t n) {
        const size_t k = std::min(n, s.size() - pos);
        std::copy(s.begin() + static_cast<long>(pos), s.begin() + static_cast<long>(pos + k), out);
        pos += k;
        return k;
      },
      cq);
}

BeatResult track_beats(const OnsetCurve& oc, const BeatTrackerParams& p) {
  BeatResult res;
  const double fr = oc.frame_rate;
  const int n = static_cast<int>(oc.d.size());
  double dsum = 0;
  for (float v : oc.d) dsum += v;
  if (oc.rms < 1e-4 || n < static_cast<int>(2 * fr) || dsum <= 1e-6) {
    res.silent = true;
    return res;
  }
  std::vector<double> o = normalise(oc.d, fr);
  if (oc.csd.size() == oc.d.size()) {
    const std::vector<double> c = normalise(oc.csd, fr, p.mean_window_s);
    for (size_t i = 0; i < o.size(); ++i) o[i] = p.d_weight * o[i] + p.csd_weight * c[i];
  }
  // For the tempo, a slightly blurred onset curve: a beat period is rarely a whole number of frames,
  // and sharp peaks would favour whichever multiple of the period happens to fall on a whole frame.
  const std::vector<double> os = gaussian_smooth(o, 0.02 * fr);

  // Tempo candidates: lags from max_bpm to min_bpm.
  const int lag_min = std::max(2, static_cast<int>(std::floor(60.0 * fr / p.max_bpm)));
  const int lag_max = static_cast<int>(std::ceil(60.0 * fr / p.min_bpm));
  const int nl = lag_max - lag_min + 1;
  const int win = std::min(n, static_cast<int>(p.window_s * fr));
  const int hop = std::max(1, static_cast<int>(p.hop_s * fr));
  std::vector<int> starts;
  for (int s = 0; s + win <= n; s += hop) starts.push_back(s);
  if (starts.empty() || starts.back() + win < n) starts.push_back(std::max(0, n - win));
  const size_t nw = starts.size();

  // Per window: autocorrelation, enhanced by its values at 2x and 3x the lag (a beat period also has
  // energy at its multiples), times the tempo prior; as log-likelihoods for the Viterbi path.
  std::vector<std::vector<double>> score(nw, std::vector<double>(static_cast<size_t>(nl)));
  std::vector<double> ac(static_cast<size_t>(3 * lag_max + 1));
  for (size_t w = 0; w < nw; ++w) {
    const int s0 = starts[w];
    for (int lag = 0; lag <= 3 * lag_max; ++lag) {
      double acc = 0;
      for (int t = s0; t + lag < s0 + win; ++t) acc += os[static_cast<size_t>(t)] * os[static_cast<size_t>(t + lag)];
      ac[static_cast<size_t>(lag)] = acc / std::max(1, win - lag);
    }
    for (int l = lag_min; l <= lag_max; ++l) {
      const double enhanced = ac[static_cast<size_t>(l)] + p.w2 * ac[static_cast<size_t>(2 * l)] + p.w3 * ac[static_cast<size_t>(3 * l)];
      const double bpm = 60.0 * fr / l;
      const double oct = std::log2(bpm / p.prior_bpm) / p.prior_octaves;
      score[w][static_cast<size_t>(l - lag_min)] = std::log(std::max(1e-9, enhanced)) - 0.5 * oct * oct;
    }
  }
  // Viterbi over windows: tempo may change, but each change costs.
  std::vector<std::vector<int>> back(nw, std::vector<int>(static_cast<size_t>(nl)));
  std::vector<double> cost = score[0], next(static_cast<size_t>(nl));
  for (size_t w = 1; w < nw; ++w) {
    for (int j = 0; j < nl; ++j) {
      double best = -std::numeric_limits<double>::infinity();
      int arg = j;
      for (int i = 0; i < nl; ++i) {
        const double oct = std::log2(static_cast<double>(lag_min + i) / (lag_min + j));
        const double c = cost[static_cast<size_t>(i)] - p.tempo_change_penalty * std::abs(oct);
        if (c > best) best = c, arg = i;
      }
      next[static_cast<size_t>(j)] = best + score[w][static_cast<size_t>(j)];
      back[w][static_cast<size_t>(j)] = arg;
    }
    std::swap(cost, next);
  }
  std::vector<int> lag_path(nw);
  lag_path[nw - 1] = static_cast<int>(std::max_element(cost.begin(), cost.end()) - cost.begin());
  for (size_t w = nw - 1; w > 0; --w) lag_path[w - 1] = back[w][static_cast<size_t>(lag_path[w])];
  for (auto& l : lag_path) l += lag_min;
  // Period per frame: from the window whose centre is nearest.
  std::vector<double> period(static_cast<size_t>(n));
  for (int t = 0; t < n; ++t) {
    const double idx = std::clamp((t - win / 2.0) / hop, 0.0, static_cast<double>(nw - 1));
    const size_t a = static_cast<size_t>(std::floor(idx)), b = std::min(nw - 1, a + 1);
    const double f = idx - static_cast<double>(a);
    period[static_cast<size_t>(t)] = (1 - f) * lag_path[a] + f * lag_path[b];
  }
  for (int l : lag_path) res.window_bpm.push_back(60.0 * fr / l);
  std::vector<double> sorted = res.window_bpm;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  res.tempo_bpm = sorted[sorted.size() / 2];

  // Dynamic programming: each beat's score is its onset strength plus the best predecessor's score,
  // penalised by how far the interval strays (in log terms) from the local period.
  auto track = [&](const std::vector<double>& period_of) {
    std::vector<double> c(static_cast<size_t>(n));
    std::vector<int> prev(static_cast<size_t>(n), -1);
    for (int t = 0; t < n; ++t) {
      const double per = period_of[static_cast<size_t>(t)];
      double best = 0;
      int arg = -1;
      for (int tau = t - static_cast<int>(std::round(2 * per)); tau <= t - static_cast<int>(std::round(per / 2)); ++tau) {
        if (tau < 0) continue;
        const double lr = std::log((t - tau) / per);
        const double v = c[static_cast<size_t>(tau)] - p.tightness * lr * lr * 10.0;
        if (arg < 0 || v > best) best = v, arg = tau;
      }
      c[static_cast<size_t>(t)] = o[static_cast<size_t>(t)] + (arg >= 0 ? std::max(0.0, best) : 0.0);
      prev[static_cast<size_t>(t)] = arg >= 0 && best > 0 ? arg : -1;
    }
    // End on the best score within the last period.
    const int tail = static_cast<int>(std::round(period_of[static_cast<size_t>(n - 1)]));
    int t = n - 1;
    for (int i = std::max(0, n - 1 - tail); i < n; ++i)
      if (c[static_cast<size_t>(i)] > c[static_cast<size_t>(t)]) t = i;
    std::vector<int> frames;
    for (; t >= 0; t = prev[static_cast<size_t>(t)]) frames.push_back(t);
    std::reverse(frames.begin(), frames.end());
    return frames;
  };
  std::vector<int> frames = track(period);
  swing_phase_check(frames, o, p.swing_ratio);
  if (oc.low.size() == oc.d.size()) low_phase_check(frames, normalise(oc.low, fr, p.mean_window_s), p.low_ratio);
  std::vector<double> beats;
  for (int f : frames) beats.push_back(oc.time_offset + f / fr);
  // No beats where nothing sounds: drop those with no onset energy within a period either side (the DP
  // otherwise carries the grid on through a silent lead-in or tail).
  std::vector<double> prefix(static_cast<size_t>(n) + 1, 0.0);
  for (int i = 0; i < n; ++i) prefix[static_cast<size_t>(i) + 1] = prefix[static_cast<size_t>(i)] + oc.d[static_cast<size_t>(i)];
  const double floor = 0.02 * prefix.back() / n;  // 2 % of the mean onset strength
  std::erase_if(beats, [&](double b) {
    const int f = static_cast<int>(std::lround((b - oc.time_offset) * fr));
    const int per = static_cast<int>(std::round(period[static_cast<size_t>(std::clamp(f, 0, n - 1))]));
    const int a = std::clamp(f - per, 0, n), z = std::clamp(f + per + 1, 0, n);
    return z <= a || (prefix[static_cast<size_t>(z)] - prefix[static_cast<size_t>(a)]) / (z - a) < floor;
  });
  res.beats = std::move(beats);
  return res;
}

}  // namespace d2m
