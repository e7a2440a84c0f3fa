#include "bar_beat_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "offline/music/bar_repetition_meter.hpp"
#include "offline/music/chord_change_phase.hpp"
#include "offline/music/downbeat_phase.hpp"
#include "rt/audio/audio_file.hpp"
#include "rt/beat/beat_activation_model.hpp"
#include "rt/core/error.hpp"

namespace d2m {

namespace {
using Bars = BeatObservations::Bars;

// Digital silence or near it, or too short: no beats to find.
bool nothing_to_track(const FluxFeatures& f) { return f.rms < kSilentRms || f.frames.size() < 8; }

FluxFeatures run_flux(const std::function<size_t(float*, size_t)>& read, const BandFluxConfig& cfg) {
  BandFlux flux(cfg);
  FluxFeatures out;
  out.frame_rate = flux.frame_rate();
  out.bands = flux.bands();
  // Frame k ends with sample (k + 1) hop; it describes the instant latency_samples() before that.
  out.time_offset = (cfg.hop - flux.latency_samples()) / cfg.sample_rate;
  out.sample_rate = cfg.sample_rate;
  DownbeatDecimator decimator;
  std::vector<float> hop(static_cast<size_t>(cfg.hop));
  double sq = 0;
  size_t total = 0;
  for (;;) {
    const size_t n = read(hop.data(), hop.size());
    if (n == 0) break;
    std::fill(hop.begin() + static_cast<long>(n), hop.end(), 0.0f);
    for (size_t i = 0; i < n; ++i) sq += static_cast<double>(hop[i]) * hop[i];
    total += n;
    out.frames.push_back(flux.process(hop.data()));
    decimator.push(hop.data(), hop.size());
    out.chroma.push_back(flux.chroma());
    out.spectrogram.insert(out.spectrogram.end(), flux.band_magnitudes(), flux.band_magnitudes() + flux.bands());
  }
  out.rms = total ? std::sqrt(sq / static_cast<double>(total)) : 0.0;
  out.decimated = decimator.decimated();
  return out;
}
}  // namespace

FluxFeatures flux_features_of_file(const std::string& path, const BandFluxConfig& cfg) {
  AudioFileReader r(path, cfg.sample_rate);
  return run_flux([&](float* b, size_t n) { return r.read(b, n); }, cfg);
}

FluxFeatures flux_features_of_samples(const std::vector<float>& s, const BandFluxConfig& cfg) {
  size_t at = 0;
  return run_flux(
      [&](float* b, size_t n) {
        const size_t k = std::min(n, s.size() - at);
        std::copy(s.begin() + static_cast<long>(at), s.begin() + static_cast<long>(at + k), b);
        at += k;
        return k;
      },
      cfg);
}

std::string tempo_range_problem(double min_bpm, double max_bpm) {
  const auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  for (double v : {min_bpm, max_bpm})
    if (!std::isfinite(v) || v < kSlowestUserBpm || v > kFastestUserBpm)
      return "a tempo range must lie within " + num(kSlowestUserBpm) + "-" + num(kFastestUserBpm) + " bpm, not " + num(min_bpm) + "-" + num(max_bpm);
  if (!(max_bpm > min_bpm)) return "in a tempo range of " + num(min_bpm) + "-" + num(max_bpm) + " bpm the fastest tempo is not above the slowest";
  if (!(max_bpm >= 1.1 * min_bpm))
    return "a tempo range of " + num(min_bpm) + "-" + num(max_bpm) + " bpm is too narrow: the fastest tempo must be at least 10 % above the slowest";
  return {};
}

BarPointerConfig bar_pointer_config_for(double frame_rate, const BarPointerConfig& config) {
  BarPointerConfig c = config;
  c.frame_rate = frame_rate;
  return c;
}

BarBeats track_bar_beats(const FluxFeatures& f, const RhythmModel& model, const BarPointerConfig& config) {
  if (nothing_to_track(f)) return bar_beats_of_path(f, {}, model);
  const BarPointerSpace space(bar_pointer_config_for(f.frame_rate, config), model);
  return with_song_bars(f, bar_beats_of_path(f, bar_pointer_decode(space, model, f.frames, &f.chroma), model), model);
}

BeatObservations BeatObservations::defaults() {
  BeatObservations o;
  o.network = BeatNetwork::has_builtin() ? &BeatNetwork::builtin_offline() : nullptr;
  o.bars = o.network ? Bars::downbeat : Bars::song;
  return o;
}

const RhythmModel& BeatObservations::structure() const {
  if (network) return builtin_activation_structure();
  return model ? *model : RhythmModel::builtin();
}

std::vector<float> network_activations(const FluxFeatures& f, const BeatNetwork& net) {
  if (f.bands != net.bands())
    throw InputError("the beat network reads " + std::to_string(net.bands()) + " bands and the spectrogram has " + std::to_string(f.bands));
  return beat_activations(net, f.spectrogram.data(), static_cast<int>(f.frames.size()));
}

BarBeats track_bar_beats(const FluxFeatures& f, const BeatObservations& obs, const BarPointerConfig& config) {
  if (!obs.network) {
    const RhythmModel& model = obs.structure();
    if (nothing_to_track(f)) return bar_beats_of_path(f, {}, model);
    const BarPointerSpace space(bar_pointer_config_for(f.frame_rate, config), model);
    BarBeats decoded = bar_beats_of_path(f, bar_pointer_decode(space, model, f.frames, &f.chroma), model);
    // The spectral-change phase needs the network's downbeats beside it: without them, the song's.
    return obs.bars != Bars::path ? with_song_bars(f, std::move(decoded), model) : decoded;
  }
  const RhythmModel& structure = obs.structure();
  if (nothing_to_track(f)) return bar_beats_of_path(f, {}, structure);
  BarPointerConfig c = bar_pointer_config_for(f.frame_rate, config);
  c.observation_weight = obs.network_weight;
  const BarPointerSpace space(c, structure);
  BarPointerViterbi viterbi(space, structure);
  viterbi.reserve(f.frames.size());
  const std::vector<float> act = network_activations(f, *obs.network);
  std::vector<float> ll(static_cast<size_t>(structure.classes()));
  for (size_t t = 0; t < f.frames.size(); ++t) {
    activation_log_likelihoods(&act[t * BeatNetwork::kOutputs], structure.cells(), ll.data());
    viterbi.push_scored(ll.data());
  }
  BarBeats decoded = bar_beats_of_path(f, viterbi.finish(), structure);
  for (double& t : decoded.beats) t += obs.network->offset_s();
  for (double& t : decoded.downbeats) t += obs.network->offset_s();
  switch (obs.bars) {
    case Bars::song: return with_song_bars(f, std::move(decoded), structure);
    case Bars::downbeat: {
      const std::vector<double> network_downbeat = network_downbeat_at(f, act, decoded.beats, obs.network->offset_s());
      const std::vector<double> change = spectral_change_at(f, decoded.beats);
      return with_downbeat_phase(std::move(decoded), network_downbeat, change);
    }
    case Bars::path: break;
  }
  return decoded;
}

BarBeats with_song_bars(const FluxFeatures& f, BarBeats decoded, const RhythmModel& model) {
  if (decoded.silent) return decoded;
  // The bar lengths considered are the model's meters. Nested ones (2 and 4, 3 and 6) are told apart
  // by phrases rather than bars: the longer wins wherever the harmony moves in two-bar phrases, as a
  // waltz with a chord a bar in a four-bar cycle came out in 6 (bench/rhythm_model_experiments.md).
  std::vector<int> meters;
  for (const RhythmModel::Meter& m : model.meters()) meters.push_back(m.beats);
  const int repeating = meters.size() > 1 ? bar_repetition_meter(f, decoded.beats, meters).best : 0;
  const int meter = repeating > 0 ? repeating : decoded.meter;
  const int phase = chord_change_phase(f, decoded.beats, meter);
  if (phase < 0) return decoded;
  set_bar_phase(decoded, meter, phase);
  return decoded;
}

void set_bar_phase(BarBeats& b, int meter, int phase) {
  b.meter = meter;
  b.downbeats.clear();
  for (size_t i = 0; i < b.beats.size(); ++i) {
    b.beat_in_bar[i] = static_cast<int>((i + static_cast<size_t>(meter - phase)) % static_cast<size_t>(meter)) + 1;
    if (b.beat_in_bar[i] == 1) b.downbeats.push_back(b.beats[i]);
  }
}

BarBeats bar_beats_of_path(const FluxFeatures& f, const std::vector<DecodedBeat>& d, const RhythmModel& model) {
  BarBeats out;
  if (nothing_to_track(f)) {
    out.silent = true;
    return out;
  }
  // The path runs through the whole file; beats are kept only while music plays (from the first onset to
  // half a beat after the last, an onset being a frame whose flux is half its running mean or more: a
  // silent tail has features of exactly zero, a ringing one small ones).
  auto onset = [&](size_t k) { return f.frames[k][0] + f.frames[k][1] > 0.5f; };
  size_t first = 0, last = f.frames.size() - 1;
  while (first < last && !onset(first)) ++first;
  while (last > first && !onset(last)) --last;
  std::map<int, int> meters;
  std::vector<double> bpm;
  for (const DecodedBeat& b : d) {
    const double t = f.frame_time(static_cast<size_t>(b.frame)) + model.offset_s();
    const double half_beat = 30.0 / b.bpm;
    if (t < 0 || t < f.frame_time(first) - half_beat || t > f.frame_time(last) + half_beat) continue;
    out.beats.push_back(t);
    out.beat_in_bar.push_back(b.beat_in_bar);
    if (b.beat_in_bar == 1) out.downbeats.push_back(t), ++meters[b.meter];
    bpm.push_back(b.bpm);
  }
  if (!meters.empty())
    out.meter = std::max_element(meters.begin(), meters.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
  if (!bpm.empty()) {
    std::nth_element(bpm.begin(), bpm.begin() + static_cast<long>(bpm.size() / 2), bpm.end());
    out.tempo_bpm = bpm[bpm.size() / 2];
  }
  return out;
}

}  // namespace d2m
