#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace d2m {

namespace {
void standardise(std::vector<double>& v) {
  if (v.empty()) return;
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double sq = 0;
  for (double x : v) sq += (x - mean) * (x - mean);
  const double sd = std::sqrt(sq / static_cast<double>(v.size()));
  for (double& x : v) x = sd > 1e-12 ? (x - mean) / sd : 0.0;
}

// Removes each bin's local mean (8 bins below to 7 above) and what falls below zero: what is left is
// the spectrum's peaks, the notes, rather than its overall tilt.
void keep_peaks(std::vector<double>& mag) {
  std::vector<double> out(mag.size());
  for (size_t i = 0; i < mag.size(); ++i) {
    const size_t lo = i >= 8 ? i - 8 : 0, hi = std::min(mag.size(), i + 8);
    const double mean = std::accumulate(mag.begin() + static_cast<long>(lo), mag.begin() + static_cast<long>(hi), 0.0) / static_cast<double>(hi - lo);
    out[i] = std::max(0.0, mag[i] - mean);
  }
  mag.swap(out);
}

// Jensen-Shannon divergence of the two spectra's first `bins` bins, each normalised to sum 1.
double js_divergence(const std::vector<double>& p, const std::vector<double>& q, size_t bins) {
  constexpr double kEps = 1e-20;
  double sp = 0, sq = 0;
  for (size_t i = 0; i < bins; ++i) sp += p[i] + kEps, sq += q[i] + kEps;
  double d = 0;
  for (size_t i = 0; i < bins; ++i) {
    const double a = (p[i] + kEps) / sp, b = (q[i] + kEps) / sq, m = 0.5 * (a + b);
    d += 0.5 * a * std::log(a / m) + 0.5 * b * std::log(b / m);
  }
  return d;
}
}  // namespace

void DownbeatDecimator::push(const float* hop, size_t n) {
  buf_.assign(hop, hop + n);
  size_t len = n;
  for (HalfbandDecimator& h : half_) {
    h.process(buf_.data(), len, buf_.data());
    len /= 2;
  }
  out_.insert(out_.end(), buf_.begin(), buf_.begin() + static_cast<long>(len));
}

std::vector<double> spectral_change_at(const FluxFeatures& f, const std::vector<double>& beats) {
  if (beats.size() < 3 || f.sample_rate <= 0 || f.decimated.empty()) return {};
  const double rate = f.sample_rate / DownbeatDecimator::kFactor;
  // A frame of 1.3 s (a beat at 46 bpm) at most, as a power of two; the bins below a quarter of the
  // half spectrum's (about 340 Hz at 44.1 kHz): the bass and the lower harmony.
  int frame = 2;
  while (frame < static_cast<int>(rate * 1.3)) frame *= 2;
  const size_t bins = std::min<size_t>(512, static_cast<size_t>(frame / 8));
  const double delay = static_cast<double>(DownbeatDecimator::kDelay) / DownbeatDecimator::kFactor;  // decimated samples
  auto sample_of = [&](double t) { return static_cast<long>(std::lround(t * rate + delay)); };
  const long end = static_cast<long>(f.decimated.size());
  kiss_fftr_cfg fft = kiss_fftr_alloc(frame, 0, nullptr, nullptr);
  std::vector<float> in(static_cast<size_t>(frame));
  std::vector<kiss_fft_cpx> spectrum(static_cast<size_t>(frame / 2 + 1));
  std::vector<std::vector<double>> spectra;  // one per beat interval, while the audio lasts
  for (size_t i = 0; i + 1 < beats.size(); ++i) {
    const long a = std::max(0L, sample_of(beats[i]));
    const long b = std::min({end, sample_of(beats[i + 1]), a + frame});
    if (b - a < 8) break;
    std::fill(in.begin(), in.end(), 0.0f);
    const long n = b - a;
    for (long k = 0; k < n; ++k)
      in[static_cast<size_t>(k)] = f.decimated[static_cast<size_t>(a + k)] * static_cast<float>(0.5 - 0.5 * std::cos(2 * std::numbers::pi * k / (n - 1)));
    kiss_fftr(fft, in.data(), spectrum.data());
    std::vector<double> mag(static_cast<size_t>(frame / 2));
    for (size_t k = 0; k < mag.size(); ++k) mag[k] = std::hypot(spectrum[k].r, spectrum[k].i);
    keep_peaks(mag);
    spectra.push_back(std::move(mag));
  }
  kiss_fftr_free(fft);
  if (spectra.size() < 2) return {};
  std::vector<double> change;  // change[k]: across beat k + 1
  for (size_t k = 0; k + 1 < spectra.size(); ++k) change.push_back(js_divergence(spectra[k], spectra[k + 1], bins));
  const double mean = std::accumulate(change.begin(), change.end(), 0.0) / static_cast<double>(change.size());
  std::vector<double> out(beats.size(), mean);
  for (size_t k = 0; k < change.size(); ++k) out[k + 1] = change[k];
  return out;
}

int downbeat_phase(const std::vector<double>& network_downbeat, const std::vector<double>& spectral_change, int meter) {
  const size_t n = network_downbeat.size();
  if (meter < 2 || n < 2 * static_cast<size_t>(meter)) return -1;
  std::vector<double> a = network_downbeat, b = spectral_change;
  standardise(a);
  standardise(b);
  std::vector<double> sum(static_cast<size_t>(meter), 0.0), count(static_cast<size_t>(meter), 0.0);
  for (size_t i = 0; i < n; ++i) {
    sum[i % static_cast<size_t>(meter)] += a[i] + (i < b.size() ? b[i] : 0.0);
    count[i % static_cast<size_t>(meter)] += 1;
  }
  int best = 0;
  for (int p = 1; p < meter; ++p)
    if (sum[static_cast<size_t>(p)] / count[static_cast<size_t>(p)] > sum[static_cast<size_t>(best)] / count[static_cast<size_t>(best)]) best = p;
  return best;
}

std::vector<double> network_downbeat_at(const FluxFeatures& f, const std::vector<float>& act, const std::vector<double>& beats, double offset_s) {
  constexpr int kWindow = 3;  // frames either side: 35 ms at 86 frames a second
  const long frames = static_cast<long>(act.size() / BeatNetwork::kOutputs);
  std::vector<double> out;
  out.reserve(beats.size());
  for (double t : beats) {
    const long k = std::lround((t - offset_s - f.time_offset) * f.frame_rate);
    double best = 0;
    for (long j = std::max(0L, k - kWindow); j <= std::min(frames - 1, k + kWindow); ++j)
      best = std::max(best, static_cast<double>(act[static_cast<size_t>(j) * BeatNetwork::kOutputs + 2]));
    out.push_back(best);
  }
  return out;
}

BarBeats with_downbeat_phase(BarBeats decoded, const std::vector<double>& network_downbeat, const std::vector<double>& spectral_change) {
  if (decoded.silent || decoded.meter < 2) return decoded;
  const int meter = decoded.meter;
  const int phase = downbeat_phase(network_downbeat, spectral_change, meter);
  if (phase < 0) return decoded;
  set_bar_phase(decoded, meter, phase);
  return decoded;
}

}  // namespace d2m
