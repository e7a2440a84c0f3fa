#include "live_analyzer.hpp"

#include <samplerate.h>

#include <algorithm>
#include <cmath>

#include "rt/core/error.hpp"

namespace d2m {
namespace {

// The resampler's group delay in seconds, measured once: an impulse in, the output's peak out.
double measure_delay(int converter, double ratio, double input_rate) {
  int err = 0;
  SRC_STATE* s = src_new(converter, 1, &err);
  if (!s) return 0.0;
  const int n = 8192, at = 2000;
  std::vector<float> in(n, 0.0f), out(static_cast<size_t>(n * ratio) + 64, 0.0f);
  in[at] = 1.0f;
  SRC_DATA d{};
  d.data_in = in.data();
  d.input_frames = n;
  d.data_out = out.data();
  d.output_frames = static_cast<long>(out.size());
  d.src_ratio = ratio;
  src_process(s, &d);
  src_delete(s);
  long peak = 0;
  for (long i = 0; i < d.output_frames_gen; ++i)
    if (std::abs(out[static_cast<size_t>(i)]) > std::abs(out[static_cast<size_t>(peak)])) peak = i;
  return peak / (input_rate * ratio) - at / input_rate;
}

}  // namespace

LiveAnalyzer::LiveAnalyzer(const LiveAnalyzerConfig& c, LiveEventQueue& out, const RhythmModel& model)
    : cfg_(c), out_(out), tracker_(c.tracker, model) {
  if (c.input_rate < 8000 || c.input_rate > 384000) throw InputError("unsupported input sample rate " + std::to_string(c.input_rate));
  ratio_ = c.tracker.sample_rate / c.input_rate;
  mono_.assign(static_cast<size_t>(c.max_period), 0.0f);
  history_.assign(static_cast<size_t>(3.0 * c.input_rate), 0.0f);  // a beat at 20 bpm
  resampled_.assign(static_cast<size_t>(std::ceil(c.max_period * ratio_)) + 64, 0.0f);
  hop_.assign(static_cast<size_t>(c.tracker.hop), 0.0f);
  hop_power_.assign(static_cast<size_t>(std::max(1.0, 1.5 * c.tracker.sample_rate / c.tracker.hop)), 0.0);
  if (std::abs(ratio_ - 1.0) > 1e-9) {
    int err = 0;
    src_ = src_new(SRC_SINC_FASTEST, 1, &err);
    if (!src_) throw InputError(std::string("cannot create the resampler: ") + src_strerror(err));
    resampler_delay_s_ = measure_delay(SRC_SINC_FASTEST, ratio_, c.input_rate);
  }
  const double hop_s = c.tracker.hop / c.tracker.sample_rate;
  intensity_every_ = std::max(1, static_cast<int>(std::lround(c.intensity_every_s / hop_s)));
  tempo_every_ = std::max(1, static_cast<int>(std::lround(c.tempo_every_s / hop_s)));
  // Semitone bins from C2: C4 is bin 24, C6 bin 48 (the paper's intensity range).
  c4_ = std::min(24, tracker_.bins() - 1);
  c6_ = std::min(48, tracker_.bins() - 1);
}

LiveAnalyzer::~LiveAnalyzer() {
  if (src_) src_delete(src_);
}

int LiveAnalyzer::latency_samples() const {
  const double tracker_s = tracker_.latency_samples() / cfg_.tracker.sample_rate;
  return static_cast<int>(std::lround((tracker_s + resampler_delay_s_) * cfg_.input_rate));
}

void LiveAnalyzer::process(const float* const* ch, int nch, int frames) {
  // A period longer than the buffers (JACK's buffer size raised while we listen) is taken in chunks:
  // no frame is dropped, so the audio clock keeps time. The work stays bounded by the period's length.
  nch = std::clamp(nch, 0, kMaxChannels);
  const float* part[kMaxChannels];
  for (int done = 0; done < frames;) {
    const int n = std::min(frames - done, cfg_.max_period);
    for (int c = 0; c < nch; ++c) part[c] = ch[c] + done;
    process_chunk(part, nch, n);
    done += n;
  }
}

void LiveAnalyzer::process_chunk(const float* const* ch, int nch, int frames) {
  const float g = nch > 0 ? 1.0f / static_cast<float>(nch) : 0.0f;
  for (int i = 0; i < frames; ++i) {
    float s = 0;
    for (int c = 0; c < nch; ++c) s += ch[c][i];
    s *= g;
    if (!std::isfinite(s)) s = 0.0f;  // a broken driver must not poison the tracker
    mono_[static_cast<size_t>(i)] = s;
  }
  consume_mono(frames);
}

void LiveAnalyzer::gap(int frames) {
  // The fill: the input a whole number of beat periods before, reaching back at least the gap's length
  // (so that it is all heard input). Without a tempo yet, or reaching too far back, silence.
  const double bpm = tracker_.bpm();
  const double period = bpm > 0 ? 60.0 * cfg_.input_rate / bpm : 0.0;
  std::size_t lag = 0;
  if (period > 0) lag = static_cast<std::size_t>(std::llround(std::ceil(frames / period) * period));
  const bool fill = lag > 0 && lag < history_.size();
  const std::size_t n = history_.size();
  for (int done = 0; done < frames;) {
    const int k = std::min(frames - done, cfg_.max_period);
    for (int i = 0; i < k; ++i)
      mono_[static_cast<size_t>(i)] = fill ? history_[(history_at_ + n - lag + static_cast<size_t>(i)) % n] : 0.0f;
    consume_mono(k);
    done += k;
  }
  gap_frames_ += frames;
}

void LiveAnalyzer::consume_mono(int frames) {
  for (int i = 0; i < frames; ++i) {
    history_[history_at_] = mono_[static_cast<size_t>(i)];
    if (++history_at_ == history_.size()) history_at_ = 0;
  }
  frames_ += frames;
  const float* in = mono_.data();
  long n_in = frames;
  while (n_in > 0) {
    long produced = n_in;
    const float* res = in;
    if (src_) {
      SRC_DATA d{};
      d.data_in = in;
      d.input_frames = n_in;
      d.data_out = resampled_.data();
      d.output_frames = static_cast<long>(resampled_.size());
      d.src_ratio = ratio_;
      if (src_process(src_, &d) != 0) return;
      in += d.input_frames_used;
      n_in -= d.input_frames_used;
      produced = d.output_frames_gen;
      res = resampled_.data();
      if (d.input_frames_used == 0 && produced == 0) break;
    } else {
      n_in = 0;
    }
    for (long i = 0; i < produced; ++i) {
      hop_[hop_fill_++] = res[i];
      if (hop_fill_ == hop_.size()) run_hop(), hop_fill_ = 0;
    }
  }
  // The last hop's work, in step with the next one's samples: a period does its share, not all of it.
  tracker_.work(static_cast<double>(hop_fill_) / static_cast<double>(hop_.size()));
}

void LiveAnalyzer::run_hop() {
  // Input level: the loudest hop of the last ~1.5 s, so that the quiet between sparse beats still
  // counts as music but a second of real silence does not.
  double p = 0;
  for (float v : hop_) p += static_cast<double>(v) * v;
  hop_power_[hop_power_at_] = p / static_cast<double>(hop_.size());
  hop_power_at_ = (hop_power_at_ + 1) % hop_power_.size();
  const double level_db = 10.0 * std::log10(*std::max_element(hop_power_.begin(), hop_power_.end()) + 1e-12);
  level_db_.store(static_cast<float>(level_db), std::memory_order_relaxed);
  const bool quiet = level_db <= cfg_.silence_dbfs;
  if (quiet_ && !quiet) tracker_.reset();  // the sound after a quiet: a song starts
  quiet_ = quiet;
  MusicEvent e, level;
  bool level_changed = false;
  const bool beat = tracker_.process(hop_.data(), &e, &level, &level_changed);
  const double to_input_s = -resampler_delay_s_;
  if (beat && !quiet) {
    e.frame = frames_;
    e.time_s += to_input_s;
    out_.push(e);
    if (e.beat_in_bar == 1) {
      e.kind = MusicEvent::Kind::Downbeat;
      out_.push(e);
    }
  }
  if (level_changed) {
    level.frame = frames_;
    level.time_s += to_input_s;
    out_.push(level);
  }
  // Live intensity: the constant-Q level over C4-C6 (paper eq. 9's range), smoothed over ~0.5 s.
  double m = 0;
  const float* mags = tracker_.magnitudes();
  for (int k = c4_; k <= c6_; ++k) m += static_cast<double>(mags[k]) * mags[k];
  m /= (c6_ - c4_ + 1);
  const double hop_s = cfg_.tracker.hop / cfg_.tracker.sample_rate;
  intensity_ += (hop_s / 0.5) * (m - intensity_);
  if (++hops_to_intensity_ >= intensity_every_) {
    hops_to_intensity_ = 0;
    MusicEvent ie;
    ie.kind = MusicEvent::Kind::Intensity;
    ie.frame = frames_;
    ie.time_s = static_cast<double>(tracker_.samples_seen()) / cfg_.tracker.sample_rate + to_input_s;
    ie.value = static_cast<float>(10.0 * std::log10(intensity_ + 1e-12));
    ie.input_dbfs = static_cast<float>(level_db);
    ie.input_quiet = quiet;
    ie.bpm = tracker_.bpm();
    out_.push(ie);
  }
  if (++hops_to_tempo_ >= tempo_every_ && tracker_.bpm() > 0) {
    hops_to_tempo_ = 0;
    MusicEvent te;
    te.kind = MusicEvent::Kind::Tempo;
    te.frame = frames_;
    te.time_s = static_cast<double>(tracker_.samples_seen()) / cfg_.tracker.sample_rate + to_input_s;
    te.bpm = tracker_.bpm();
    te.meter = static_cast<std::int8_t>(tracker_.meter());
    out_.push(te);
  }
}

}  // namespace d2m
