#include "music_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rt/audio/audio_file.hpp"
#include "rt/core/error.hpp"
#include "rt/dsp/onset.hpp"

namespace d2m {

ConstantQConfig analysis_cq_config() {
  ConstantQConfig c;  // C3 to C6, window_scale 2
  c.hop = 1024;
  return c;
}

double peak_level_db(const float* x, int bins, int first, int last) {
  double power = 0;
  for (int k = std::max(0, first); k <= std::min(bins - 1, last); ++k) {
    const bool left = k == 0 || x[k] > x[k - 1];
    const bool right = k == bins - 1 || x[k] > x[k + 1];
    if (left && right) power += double(x[k]) * x[k];
  }
  return 10.0 * std::log10(power + 1e-12);
}

namespace {
std::string fmt_minutes(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  return buf;
}
}  // namespace

MusicAnalysis analyze_music(const std::string& path, const std::function<void(double)>& progress) {
  MusicAnalysis out;
  {
    AudioFileReader probe(path, 22050);
    out.sample_rate = probe.source_rate();
    out.duration_s = probe.duration_s();
  }
  if (out.duration_s > kMaxSongSeconds)
    throw InputError(path + ": " + fmt_minutes(out.duration_s) + " long; the full-song analysis takes songs up to " + fmt_minutes(kMaxSongSeconds) +
                     " (cut it, or dance to it with d2m live --file SONG --freewheel)");
  auto report = [&](double f) {
    if (progress) progress(f);
  };
  // Pass 1: the onset curve of the figures and the beat tracker's features, from one read at 44.1 kHz.
  FluxFeatures flux_features;
  {
    const double rate = 2 * beat_cq_config().sample_rate;  // see onset_curve_of_file
    const BandFluxConfig fc;
    BandFlux flux(fc);
    flux_features.frame_rate = flux.frame_rate();
    flux_features.time_offset = (fc.hop - flux.latency_samples()) / fc.sample_rate;
    std::vector<float> hop(static_cast<size_t>(fc.hop));
    size_t hop_fill = 0;
    double sq = 0;
    AudioFileReader r(path, rate);
    size_t done = 0;
    const double total = std::max(1.0, out.duration_s * rate);
    out.onsets = onset_curve_of_samples_source(
        [&](float* buf, size_t n) {
          const size_t k = r.read(buf, n);
          for (size_t i = 0; i < k; ++i) {
            sq += static_cast<double>(buf[i]) * buf[i];
            hop[hop_fill++] = buf[i];
            if (hop_fill == hop.size()) flux_features.frames.push_back(flux.process(hop.data())), hop_fill = 0;
          }
          if (k == 0 && hop_fill > 0) {
            std::fill(hop.begin() + static_cast<long>(hop_fill), hop.end(), 0.0f);
            flux_features.frames.push_back(flux.process(hop.data())), hop_fill = 0;
          }
          done += k;
          if ((done / n) % 200 == 0) report(0.5 * static_cast<double>(done) / total);
          return k;
        },
        beat_cq_config(), rate);
    flux_features.rms = done ? std::sqrt(sq / static_cast<double>(done)) : 0.0;
  }
  const BarBeats beats = track_bar_beats(flux_features);
  out.silent = beats.silent;
  out.tempo_bpm = beats.tempo_bpm;
  out.beats = beats.beats;
  out.beat_in_bar = beats.beat_in_bar;
  out.downbeats = beats.downbeats;
  out.meter = beats.meter;

  // Pass 2: the analysis CQT, accumulated per beat interval, and the intensity curve per frame.
  const ConstantQConfig cfg = analysis_cq_config();
  ConstantQ cq(cfg);
  const int bins = cq.bins();
  const int c4 = 12, c6 = bins - 1;  // C4 is one octave above C3
  out.intensity_hop_s = cfg.hop / cfg.sample_rate;
  const size_t nb = out.beats.size() > 1 ? out.beats.size() - 1 : 0;
  std::vector<float> raw_sum(nb * static_cast<size_t>(bins), 0.0f), comp_sum(raw_sum.size(), 0.0f);
  std::vector<int> count(nb, 0);
  {
    AudioFileReader r(path, cfg.sample_rate);
    std::vector<float> hop(static_cast<size_t>(cfg.hop)), mags(static_cast<size_t>(bins));
    long frame = 0;
    size_t beat = 0;
    const double total = std::max(1.0, out.duration_s / out.intensity_hop_s);
    for (;;) {
      const size_t n = r.read(hop.data(), hop.size());
      if (n == 0) break;
      std::fill(hop.begin() + static_cast<long>(n), hop.end(), 0.0f);
      cq.process(hop.data(), mags.data());
      const double t = (static_cast<double>(cfg.hop) * (frame + 1) - cq.latency_samples()) / cfg.sample_rate;
      ++frame;
      if (frame % 500 == 0) report(0.5 + 0.5 * frame / total);
      if (t < 0) continue;
      out.intensity_curve.push_back(peak_level_db(mags.data(), bins, c4, c6));
      while (beat < nb && t >= out.beats[beat + 1]) ++beat;
      if (beat < nb && t >= out.beats[beat]) {
        for (int k = 0; k < bins; ++k) {
          raw_sum[beat * static_cast<size_t>(bins) + static_cast<size_t>(k)] += mags[static_cast<size_t>(k)];
          comp_sum[beat * static_cast<size_t>(bins) + static_cast<size_t>(k)] += OnsetDetector::compress(mags[static_cast<size_t>(k)]);
        }
        ++count[beat];
      }
    }
  }
  report(1.0);
  if (out.silent || nb < 2) {
    out.segments.push_back({0.0, out.duration_s, "A", out.intensity_curve.empty() ? -120.0 : *std::max_element(out.intensity_curve.begin(), out.intensity_curve.end())});
    return out;
  }
  std::vector<float> frames(comp_sum.size());
  for (size_t b = 0; b < nb; ++b)
    for (int k = 0; k < bins; ++k) {
      const size_t i = b * static_cast<size_t>(bins) + static_cast<size_t>(k);
      frames[i] = count[b] ? comp_sum[i] / static_cast<float>(count[b]) : 0.0f;
    }
  out.structure = analyze_structure(frames, bins);

  for (const auto& s : out.structure.segments) {
    std::vector<float> mean(static_cast<size_t>(bins), 0.0f);
    int frames_in = 0;
    for (int b = s.start; b < s.end; ++b) {
      for (int k = 0; k < bins; ++k) mean[static_cast<size_t>(k)] += raw_sum[static_cast<size_t>(b) * bins + k];
      frames_in += count[static_cast<size_t>(b)];
    }
    for (auto& v : mean) v /= static_cast<float>(std::max(1, frames_in));
    const double start = s.start == 0 ? 0.0 : out.beats[static_cast<size_t>(s.start)];
    const double end = static_cast<size_t>(s.end) >= nb ? out.duration_s : out.beats[static_cast<size_t>(s.end)];
    out.segments.push_back({start, end, s.label, peak_level_db(mean.data(), bins, c4, c6)});
  }
  return out;
}

}  // namespace d2m
