#include "music_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "offline/music/downbeat_phase.hpp"
#include "rt/audio/audio_file.hpp"
#include "rt/core/error.hpp"
#include "rt/dsp/halfband.hpp"
#include "rt/dsp/onset.hpp"

namespace d2m {

ConstantQConfig analysis_cq_config() {
  ConstantQConfig c;  // C3 to C6, window_scale 2
  // C6 is 1,047 Hz: an eighth of 44.1 kHz holds the whole band, and its transform needs a quarter of the
  // FFT that 22.05 kHz does (46 ms hops either way).
  c.sample_rate = 44100.0 / 8;
  c.hop = 256;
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

std::vector<MusicBar> bars_in_time(const BarStructure& bars, const std::vector<double>& beats) {
  std::vector<MusicBar> out;
  for (const auto& b : bars.bars) out.push_back({b.start == 0 ? 0.0 : beats[static_cast<size_t>(b.start)], b.label, b.repeats});
  return out;
}

namespace {

// A second thread that runs the jobs handed to it, in order: the beat path's forward pass and the
// analysis CQT run there while the reading thread decodes and makes the band flux. At most kMaxQueued
// jobs wait (the reader waits beyond that), so that a fast read does not queue up a whole song's samples.
// Whatever way the analysis ends, the thread is stopped and joined; a job's exception is rethrown by
// finish().
class OrderedWorker {
 public:
  OrderedWorker() : thread_([this] { run(); }) {}
  ~OrderedWorker() {  // the analysis failed: what is still queued is not wanted
    {
      std::lock_guard<std::mutex> lock(mu_);
      queue_.clear();
    }
    stop();
  }
  OrderedWorker(const OrderedWorker&) = delete;
  OrderedWorker& operator=(const OrderedWorker&) = delete;
  void post(std::function<void()> job) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      room_.wait(lock, [this] { return queue_.size() < kMaxQueued || error_; });
      if (error_) return;  // finish() says why
      queue_.push_back(std::move(job));
    }
    ready_.notify_one();
  }
  // Jobs posted and not yet started.
  size_t backlog() {
    std::lock_guard<std::mutex> lock(mu_);
    return queue_.size();
  }
  // Waits for every job posted.
  void finish() {
    stop();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  static constexpr size_t kMaxQueued = 64;
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
    }
    ready_.notify_one();
    if (thread_.joinable()) thread_.join();
  }
  void run() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mu_);
        ready_.wait(lock, [this] { return !queue_.empty() || done_; });
        if (queue_.empty()) return;  // done, and everything posted has run
        job = std::move(queue_.front());
        queue_.pop_front();
      }
      room_.notify_one();
      try {
        job();
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu_);
        error_ = std::current_exception();
        queue_.clear();
        room_.notify_all();
        return;
      }
    }
  }

  std::deque<std::function<void()>> queue_;
  std::mutex mu_;
  std::condition_variable ready_, room_;
  bool done_ = false;
  std::exception_ptr error_;  // a job's: no job runs after it
  std::thread thread_;  // last: started once everything it uses exists
};

std::string fmt_minutes(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  return buf;
}
}  // namespace

MusicAnalysis analyze_music(const std::string& path, const std::function<void(double)>& progress, const BarPointerConfig& tracker) {
  MusicAnalysis out;
  // One read at 44.1 kHz feeds both streams: the beat tracker's band flux at that rate, and the analysis
  // CQT on the signal halved three times, kept frame by frame until the beats say where each belongs.
  const BandFluxConfig fc;
  AudioFileReader reader(path, fc.sample_rate);
  out.sample_rate = reader.source_rate();
  out.duration_s = reader.duration_s();
  if (out.duration_s > kMaxSongSeconds)
    throw InputError(path + ": " + fmt_minutes(out.duration_s) + " long; the full-song analysis takes songs up to " + fmt_minutes(kMaxSongSeconds) +
                     " (cut it, or dance to it with d2m live --file SONG --freewheel)");
  auto report = [&](double f) {
    if (progress) progress(f);
  };
  BandFlux flux(fc);
  FluxFeatures flux_features;
  flux_features.frame_rate = flux.frame_rate();
  flux_features.time_offset = (fc.hop - flux.latency_samples()) / fc.sample_rate;
  // The beat path's forward pass and the analysis CQT run on a second thread as the samples come: the
  // read, the band flux, the rhythm model's likelihoods and the halving of the signal for the CQT on one
  // core, the rest on the other (about even). The worker first builds the beat path's state space while
  // the reader makes the CQT's kernels and reads the first samples.
  const RhythmModel& model = RhythmModel::builtin();
  // With the beat network (the default), the path is decoded once the whole song is read: the network
  // looks ahead as well as back. The rhythm model's path runs beside the reading.
  const BeatObservations observations = BeatObservations::defaults();
  const bool network = observations.network != nullptr;
  flux_features.bands = flux.bands();
  std::optional<BarPointerSpace> space;
  std::optional<BarPointerViterbi> viterbi;
  const ConstantQConfig cfg = analysis_cq_config();
  std::optional<ConstantQ> cq;
  HalfbandDecimator half[3];  // 44.1 to 22.05, 11.025 and 5.5125 kHz
  const int bins = cfg.bins;
  const int c4 = 12, c6 = bins - 1;  // C4 is one octave above C3
  out.intensity_hop_s = cfg.hop / cfg.sample_rate;
  double first_time = 0;         // of CQT frame 0 (below, once the CQT is made)
  std::vector<float> cq_frames;  // frames x bins, from the first centred at t >= 0, give or take the decimator
  long cq_first = -1;            // the first kept frame's index
  cq_frames.reserve(static_cast<size_t>(out.duration_s / out.intensity_hop_s + 2) * static_cast<size_t>(bins));
  const size_t flux_hop = static_cast<size_t>(fc.hop), cq_block = 8 * static_cast<size_t>(cfg.hop);
  // The reading thread halves the signal three times; the worker's CQT takes it a hop at a time (its
  // state and the frames are the worker's alone until worker.finish()).
  const auto cq_hop = static_cast<size_t>(cfg.hop);
  std::vector<float> cq_in(cq_block), cq_half(cq_block / 2), mags(static_cast<size_t>(bins));
  size_t cq_fill = 0;
  long cq_frame = 0;
  auto analysis_frames = [&](const std::vector<float>& hops) {
    for (size_t h = 0; h + cq_hop <= hops.size(); h += cq_hop) {
      cq->process(&hops[h], mags.data());
      // The curve's value k is at k hops: it starts with the frame centred nearest 0.
      if (first_time + static_cast<double>(cq_frame) * out.intensity_hop_s > -0.5 * out.intensity_hop_s) {
        if (cq_first < 0) cq_first = cq_frame;
        out.intensity_curve.push_back(peak_level_db(mags.data(), bins, c4, c6));
        cq_frames.insert(cq_frames.end(), mags.begin(), mags.end());
      }
      ++cq_frame;
    }
  };
  std::vector<float> halved;  // hops for the CQT, not yet handed over
  auto halve = [&] {
    half[0].process(cq_in.data(), cq_block, cq_half.data());
    half[1].process(cq_half.data(), cq_block / 2, cq_half.data());  // in place: it reads each sample before writing half as many
    halved.resize(halved.size() + cq_hop);
    half[2].process(cq_half.data(), cq_block / 4, halved.data() + halved.size() - cq_hop);
  };
  OrderedWorker worker;  // after everything its jobs use: stopped before any of it goes
  if (!network) worker.post([&] {
    space.emplace(bar_pointer_config_for(flux_features.frame_rate, tracker), model);
    viterbi.emplace(*space, model);
    // Room for the song as its header says, up to six minutes: the room is mapped at once, and a
    // header's length is only a claim until the samples are there (a longer song grows it).
    viterbi->reserve(static_cast<size_t>(std::min(out.duration_s, 360.0) * flux_features.frame_rate) + 16);
  });
  cq.emplace(cfg);
  // Frame f's window ends hop * (f + 1) samples in, at the CQT's rate, and each decimator delays it.
  first_time = (static_cast<double>(cfg.hop) - cq->latency_samples()) / cfg.sample_rate -
               HalfbandDecimator::kDelay * (1.0 + 2.0 + 4.0) / fc.sample_rate;
  const auto classes = static_cast<size_t>(model.classes());
  // Small batches: the worker starts soon and ends soon after the read. The rhythm model's likelihoods
  // are computed by whichever thread is ahead: by the reader while the worker has more than a batch's
  // work waiting, else by the worker. Which side is slower depends on the machine (the FFTs and the
  // decoding on one, the Viterbi on the other); the numbers are the same either way.
  constexpr size_t kBatch = 64;
  std::vector<float> batch;  // per frame, its log-likelihood under each class (when the reader scores)
  std::vector<FluxFrame> batch_frames;  // or the frames, for the worker to score
  std::vector<Chroma> batch_chroma;
  bool reader_scores = false;
  batch.reserve(kBatch * classes);
  batch_frames.reserve(kBatch);
  batch_chroma.reserve(kBatch);
  auto hand_over = [&] {
    if (batch_chroma.empty()) return;
    if (network) {
      batch_frames.clear();
      batch_chroma.clear();
      return;
    }
    worker.post([&viterbi, &model, classes, scores = std::move(batch), frames = std::move(batch_frames), chroma = std::move(batch_chroma)]() mutable {
      if (scores.empty()) {
        scores.resize(frames.size() * classes);
        for (size_t i = 0; i < frames.size(); ++i) model.log_likelihoods(frames[i], &scores[i * classes]);
      }
      for (size_t i = 0; i < chroma.size(); ++i) viterbi->push_scored(&scores[i * classes], &chroma[i]);
    });
    batch.clear();
    batch_frames.clear();
    batch_chroma.clear();
    batch.reserve(kBatch * classes);  // moved away with its memory: room for the next batch at once
    batch_frames.reserve(kBatch);
    batch_chroma.reserve(kBatch);
    reader_scores = worker.backlog() > 5;  // a batch and the four blocks of samples that came with it
  };
  auto hand_over_halved = [&] {
    if (halved.empty()) return;
    worker.post([&analysis_frames, hops = std::move(halved)] { analysis_frames(hops); });
    halved.clear();
  };
  flux_features.sample_rate = fc.sample_rate;
  DownbeatDecimator decimator;  // for the bar lines (offline/music/downbeat_phase), with the network
  auto flux_frame = [&](const float* hop) {
    flux_features.frames.push_back(flux.process(hop));
    if (network) flux_features.spectrogram.insert(flux_features.spectrogram.end(), flux.band_magnitudes(), flux.band_magnitudes() + flux.bands());
    if (network) decimator.push(hop, static_cast<size_t>(fc.hop));
    if (reader_scores) {
      batch.resize(batch.size() + classes);
      model.log_likelihoods(flux_features.frames.back(), batch.data() + batch.size() - classes);
    } else {
      batch_frames.push_back(flux_features.frames.back());
    }
    batch_chroma.push_back(flux.chroma());
    flux_features.chroma.push_back(flux.chroma());
    if (batch_chroma.size() >= kBatch) hand_over();
  };
  {
    std::vector<float> flux_in(flux_hop);
    size_t flux_fill = 0;
    double sq = 0;
    size_t done = 0;
    const double total = std::max(1.0, out.duration_s * fc.sample_rate);
    std::vector<float> block(8192);
    for (;;) {
      const size_t k = reader.read(block.data(), block.size());
      // Four partial sums of squares: one chain of additions would wait on itself at every sample.
      double part[4] = {0, 0, 0, 0};
      size_t s = 0;
      for (; s + 4 <= k; s += 4)
        for (size_t j = 0; j < 4; ++j) part[j] += static_cast<double>(block[s + j]) * block[s + j];
      for (; s < k; ++s) part[0] += static_cast<double>(block[s]) * block[s];
      sq += (part[0] + part[1]) + (part[2] + part[3]);
      // The block into both streams' frames, a run at a time.
      const auto feed = [&](std::vector<float>& frame, size_t& fill, auto&& full) {
        for (size_t i = 0; i < k;) {
          const size_t n = std::min(k - i, frame.size() - fill);
          std::copy_n(block.begin() + static_cast<long>(i), n, frame.begin() + static_cast<long>(fill));
          i += n, fill += n;
          if (fill == frame.size()) full(), fill = 0;
        }
      };
      feed(flux_in, flux_fill, [&] { flux_frame(flux_in.data()); });
      feed(cq_in, cq_fill, halve);
      done += k;
      if (k == 0) break;
      hand_over_halved();
      report(0.8 * static_cast<double>(done) / total);
    }
    // The last partial hops, completed with silence.
    if (flux_fill > 0) {
      std::fill(flux_in.begin() + static_cast<long>(flux_fill), flux_in.end(), 0.0f);
      flux_frame(flux_in.data());
    }
    hand_over();
    if (cq_fill > 0) {
      std::fill(cq_in.begin() + static_cast<long>(cq_fill), cq_in.end(), 0.0f);
      halve();
    }
    hand_over_halved();
    flux_features.rms = done ? std::sqrt(sq / static_cast<double>(done)) : 0.0;
  }
  worker.finish();
  flux_features.decimated = decimator.decimated();
  const BarBeats beats = network ? track_bar_beats(flux_features, observations, tracker)
                                 : with_song_bars(flux_features, bar_beats_of_path(flux_features, viterbi->finish(), model), model);
  report(0.95);
  out.silent = beats.silent;
  out.tempo_bpm = beats.tempo_bpm;
  out.beats = beats.beats;
  out.beat_in_bar = beats.beat_in_bar;
  out.downbeats = beats.downbeats;
  out.meter = beats.meter;

  // The analysis frames, accumulated per beat interval.
  const size_t nb = out.beats.size() > 1 ? out.beats.size() - 1 : 0;
  std::vector<float> raw_sum(nb * static_cast<size_t>(bins), 0.0f), comp_sum(raw_sum.size(), 0.0f);
  std::vector<int> count(nb, 0);
  {
    size_t beat = 0;
    const size_t kept = cq_frames.size() / static_cast<size_t>(bins);
    for (size_t f = 0; f < kept; ++f) {
      const double t = first_time + static_cast<double>(cq_first + static_cast<long>(f)) * out.intensity_hop_s;
      while (beat < nb && t >= out.beats[beat + 1]) ++beat;
      if (beat >= nb || t < out.beats[beat]) continue;
      const float* m = &cq_frames[f * static_cast<size_t>(bins)];
      for (int k = 0; k < bins; ++k) {
        raw_sum[beat * static_cast<size_t>(bins) + static_cast<size_t>(k)] += m[k];
        comp_sum[beat * static_cast<size_t>(bins) + static_cast<size_t>(k)] += OnsetDetector::compress(m[k]);
      }
      ++count[beat];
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
  out.beat_features = std::move(frames);
  out.feature_bins = bins;

  // Two levels: sections from the time-lag matrix's repeated phrases (the paper's segmentation, robust
  // to a change of instrument), and within them which bar repeats which.
  out.bars = bars_in_time(find_bar_structure(out.structure, out.beat_in_bar), out.beats);
  const auto& phrases = out.structure.segments;
  for (const auto& s : phrases) {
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
