// Development harness for the offline beat tracker: onset curves of every clip of ../shared/data/audio are
// computed once (cached in /tmp), then the tracker runs with the parameters given as KEY=VALUE arguments,
// and each clip's F-measure (+-70 ms, first 5 s ignored, as mir_eval) and tempo ratio are printed with the
// mean. bench/beat_accuracy.sh, with mir_eval and the peers, remains the reference measurement.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "offline/beat_tracker.hpp"
#include "rt/audio_file.hpp"
#include "rt/complex_onset.hpp"
#include "rt/online_beat_tracker.hpp"
#include <map>

using namespace d2m;
namespace fs = std::filesystem;

namespace {

std::vector<double> load_beats(const fs::path& p) {
  std::vector<double> b;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') b.push_back(std::stod(line));
  return b;
}

double g_offset_sum = 0;
long g_offset_n = 0;

double f_measure(std::vector<double> ref, std::vector<double> est) {
  std::erase_if(ref, [](double t) { return t < 5.0; });
  std::erase_if(est, [](double t) { return t < 5.0; });
  if (ref.empty() || est.empty()) return 0.0;
  size_t i = 0, j = 0, hit = 0;
  while (i < ref.size() && j < est.size()) {
    const double d = est[j] - ref[i];
    if (std::abs(d) <= 0.07) ++hit, ++i, ++j, g_offset_sum += d, ++g_offset_n;
    else if (d < 0) ++j;
    else ++i;
  }
  const double p = static_cast<double>(hit) / est.size(), r = static_cast<double>(hit) / ref.size();
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}

OnsetCurve cached_curve(const fs::path& flac) {
  const fs::path cache = fs::temp_directory_path() / ("d2m-sweep6-" + flac.stem().string() + ".oc");
  OnsetCurve oc;
  if (fs::exists(cache) && fs::last_write_time(cache) > fs::last_write_time(flac)) {
    std::ifstream in(cache, std::ios::binary);
    size_t n = 0;
    in.read(reinterpret_cast<char*>(&oc.frame_rate), sizeof(double));
    in.read(reinterpret_cast<char*>(&oc.time_offset), sizeof(double));
    in.read(reinterpret_cast<char*>(&oc.rms), sizeof(double));
    in.read(reinterpret_cast<char*>(&oc.duration_s), sizeof(double));
    in.read(reinterpret_cast<char*>(&n), sizeof(size_t));
    oc.d.resize(n);
    in.read(reinterpret_cast<char*>(oc.d.data()), static_cast<std::streamsize>(n * sizeof(float)));
    oc.csd.resize(n);
    in.read(reinterpret_cast<char*>(oc.csd.data()), static_cast<std::streamsize>(n * sizeof(float)));
    oc.low.resize(n);
    in.read(reinterpret_cast<char*>(oc.low.data()), static_cast<std::streamsize>(n * sizeof(float)));
    if (in) return oc;
  }
  oc = onset_curve_of_file(flac.string());
  std::ofstream out(cache, std::ios::binary);
  const size_t n = oc.d.size();
  out.write(reinterpret_cast<const char*>(&oc.frame_rate), sizeof(double));
  out.write(reinterpret_cast<const char*>(&oc.time_offset), sizeof(double));
  out.write(reinterpret_cast<const char*>(&oc.rms), sizeof(double));
  out.write(reinterpret_cast<const char*>(&oc.duration_s), sizeof(double));
  out.write(reinterpret_cast<const char*>(&n), sizeof(size_t));
  out.write(reinterpret_cast<const char*>(oc.d.data()), static_cast<std::streamsize>(n * sizeof(float)));
  out.write(reinterpret_cast<const char*>(oc.csd.data()), static_cast<std::streamsize>(n * sizeof(float)));
  out.write(reinterpret_cast<const char*>(oc.low.data()), static_cast<std::streamsize>(n * sizeof(float)));
  return oc;
}

}  // namespace

// The Queen Mary detection function of a clip (bench/qm_beats --df), as an onset curve: for diagnosis only.
OnsetCurve qm_curve(const fs::path& flac) {
  const fs::path cache = fs::temp_directory_path() / ("d2m-sweep-qm-" + flac.stem().string() + ".txt");
  if (!fs::exists(cache)) {
    const std::string cmd = std::string(QM_BEATS) + " --df '" + flac.string() + "' > '" + cache.string() + "'";
    if (std::system(cmd.c_str()) != 0) return {};
  }
  OnsetCurve oc;
  oc.frame_rate = 44100.0 / 512;
  oc.time_offset = 0;
  oc.rms = 1;
  std::ifstream in(cache);
  double v;
  while (in >> v) oc.d.push_back(static_cast<float>(v));
  oc.duration_s = oc.d.size() / oc.frame_rate;
  return oc;
}

// d2m's complex difference computed at 44.1 kHz (1024 / 512), for comparison with Queen Mary's.
OnsetCurve csd44_curve(const fs::path& flac) {
  const fs::path cache = fs::temp_directory_path() / ("d2m-sweep-csd44-" + flac.stem().string() + ".txt");
  OnsetCurve oc;
  oc.frame_rate = 44100.0 / 512;
  oc.rms = 1;
  if (!fs::exists(cache)) {
    AudioFileReader r(flac.string(), 44100.0);
    ComplexOnset co(1024, 512);
    std::vector<float> hop(512);
    std::ofstream out(cache);
    size_t n;
    while ((n = r.read(hop.data(), hop.size())) > 0) {
      std::fill(hop.begin() + static_cast<long>(n), hop.end(), 0.0f);
      out << co.process(hop.data()) << "\n";
    }
  }
  std::ifstream in(cache);
  double v;
  while (in >> v) oc.d.push_back(static_cast<float>(v));
  oc.time_offset = -512.0 / 44100;  // push i is centred at 512 (i + 1) - 512
  oc.duration_s = oc.d.size() / oc.frame_rate;
  return oc;
}

// The causal live tracker on the whole clip (audio at its rate, cached in memory for the run).
std::vector<double> online_beats(const fs::path& flac, const OnlineBeatConfig& cfg) {
  static std::map<std::string, std::vector<float>> cache;
  auto& audio = cache[flac.string()];
  if (audio.empty()) audio = read_audio_mono(flac.string(), cfg.sample_rate);
  OnlineBeatTracker tr(cfg);
  MusicEvent e;
  std::vector<double> beats;
  for (size_t i = 0; i + static_cast<size_t>(cfg.hop) <= audio.size(); i += static_cast<size_t>(cfg.hop))
    if (tr.process(&audio[i], &e)) beats.push_back(e.time_s);
  return beats;
}

int main(int argc, char** argv) {
  BeatTrackerParams p;
  OnlineBeatConfig oc_cfg;
  bool online = false;
  bool use_qm = false, use_csd44 = false;
  for (int i = 1; i < argc; ++i) {
    const char* eq = std::strchr(argv[i], '=');
    if (!eq) continue;
    const std::string k(argv[i], static_cast<size_t>(eq - argv[i]));
    const double v = std::atof(eq + 1);
    if (k == "online") online = v > 0;
    else if (k == "o_prior_bpm") oc_cfg.prior_bpm = v;
    else if (k == "o_window_s") oc_cfg.window_s = v;
    else if (k == "o_tightness") oc_cfg.tightness = v;
    else if (k == "o_mean_memory_s") oc_cfg.mean_memory_s = v;
    else if (k == "o_tempo_change_penalty") oc_cfg.tempo_change_penalty = v;
    else if (k == "o_tempo_every_s") oc_cfg.tempo_every_s = v;
    else if (k == "o_w2") oc_cfg.w2 = v;
    else if (k == "o_w3") oc_cfg.w3 = v;
    else if (k == "o_prior_octaves") oc_cfg.prior_octaves = v;
    else if (k == "o_swing_ratio") oc_cfg.swing_ratio = v;
    else if (k == "o_low_ratio") oc_cfg.low_ratio = v;
    else if (k == "o_sp") oc_cfg.swing_periods = int(v);
    else if (k == "df") use_qm = std::string(eq + 1) == "qm", use_csd44 = std::string(eq + 1) == "csd44";
    else if (k == "prior_bpm") p.prior_bpm = v;
    else if (k == "prior_octaves") p.prior_octaves = v;
    else if (k == "window_s") p.window_s = v;
    else if (k == "tempo_change_penalty") p.tempo_change_penalty = v;
    else if (k == "tightness") p.tightness = v;
    else if (k == "min_bpm") p.min_bpm = v;
    else if (k == "max_bpm") p.max_bpm = v;
    else if (k == "d_weight") p.d_weight = v;
    else if (k == "mean_window_s") p.mean_window_s = v;
    else if (k == "w2") p.w2 = v;
    else if (k == "w3") p.w3 = v;
    else if (k == "csd_weight") p.csd_weight = v;
    else if (k == "swing_ratio") p.swing_ratio = v;
    else if (k == "low_ratio") p.low_ratio = v;
    else std::fprintf(stderr, "unknown parameter %s\n", k.c_str());
  }
  const fs::path data = fs::path(D2M_SOURCE_DIR) / ".." / "shared" / "data" / "audio";
  std::vector<fs::path> clips;
  for (const auto& d : fs::recursive_directory_iterator(data))
    if (d.path().extension() == ".flac") clips.push_back(d.path());
  std::sort(clips.begin(), clips.end());
  double sum = 0;
  for (const auto& c : clips) {
    const auto ref = load_beats(fs::path(c).replace_extension(".beats"));
    BeatResult r;
    if (online) {
      r.beats = online_beats(c, oc_cfg);
      std::vector<double> ib;
      for (size_t i = 1; i < r.beats.size(); ++i) ib.push_back(r.beats[i] - r.beats[i - 1]);
      if (!ib.empty()) {
        std::nth_element(ib.begin(), ib.begin() + static_cast<long>(ib.size() / 2), ib.end());
        r.tempo_bpm = 60.0 / ib[ib.size() / 2];
      }
    } else {
      r = track_beats(use_qm ? qm_curve(c) : use_csd44 ? csd44_curve(c) : cached_curve(c), p);
    }
    const double f = f_measure(ref, r.beats);
    std::vector<double> ibi;
    for (size_t i = 1; i < ref.size(); ++i) ibi.push_back(ref[i] - ref[i - 1]);
    std::nth_element(ibi.begin(), ibi.begin() + static_cast<long>(ibi.size() / 2), ibi.end());
    const double true_bpm = 60.0 / ibi[ibi.size() / 2];
    std::printf("%-30s F %.3f  tempo %6.1f / true %6.1f = %.2f\n", c.stem().c_str(), f, r.tempo_bpm, true_bpm, r.tempo_bpm / true_bpm);
    sum += f;
  }
  std::printf("mean F %.3f over %zu clips; matched beats are %+.1f ms from the truth on average\n", sum / clips.size(), clips.size(),
              1e3 * g_offset_sum / std::max(1L, g_offset_n));
}
