// The Queen Mary beat tracker (Debian libqm-dsp, as in Sonic Visualiser's and Mixxx's bar and beat
// tracker) run the way its Vamp plugin runs it: complex spectral difference detection function at 512-
// sample steps of 44.1 kHz audio, TempoTrackV2 beat period and beats; with --bars, the plugin's bar
// tracker's downbeats too (DownBeat at 4 beats a bar, its default, on the audio decimated by 16). A peer
// for bench/beat_accuracy.sh.
// Usage: qm_beats [--bars] SONG  -> one beat time in seconds per line (with --bars: time, place in bar).
#include <dsp/onsets/DetectionFunction.h>
#include <dsp/tempotracking/DownBeat.h>
#include <dsp/tempotracking/TempoTrackV2.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "rt/audio/audio_file.hpp"

int main(int argc, char** argv) {
  const bool df_only = argc == 3 && std::string(argv[1]) == "--df";
  const bool bars = argc == 3 && std::string(argv[1]) == "--bars";
  if (argc != 2 && !df_only && !bars) {
    std::fprintf(stderr, "usage: qm_beats [--df|--bars] SONG\n");
    return 2;
  }
  if (argc == 3) argv[1] = argv[2];
  try {
    const double rate = 44100.0;
    const std::vector<float> audio = d2m::read_audio_mono(argv[1], rate);
    DFConfig cfg{};
    cfg.stepSize = 512;
    cfg.frameLength = 1024;
    cfg.DFType = DF_COMPLEXSD;
    cfg.dbRise = 3;
    cfg.adaptiveWhitening = false;
    cfg.whiteningRelaxCoeff = -1;
    cfg.whiteningFloor = -1;
    DetectionFunction df(cfg);
    std::vector<double> frame(cfg.frameLength), values;
    for (size_t start = 0; start + cfg.frameLength <= audio.size(); start += cfg.stepSize) {
      for (size_t i = 0; i < cfg.frameLength; ++i) frame[i] = audio[start + i];
      values.push_back(df.processTimeDomain(frame.data()));
    }
    // As the plugin does: the first two values are start-up silence.
    std::vector<double> d(values.begin() + std::min<size_t>(2, values.size()), values.end());
    if (df_only) {
      for (double v : d) std::printf("%.6g\n", v);  // the detection function, one value per 512-sample step
      return 0;
    }
    std::vector<double> period(d.size(), 0.0), tempi, beats;
    TempoTrackV2 tt(static_cast<float>(rate), cfg.stepSize);
    tt.calculateBeatPeriod(d, period, tempi);
    tt.calculateBeats(d, period, beats);
    if (!bars) {
      for (double b : beats) std::printf("%.3f\n", b * cfg.stepSize / rate);
      return 0;
    }
    constexpr int kBeatsPerBar = 4;
    DownBeat db(static_cast<float>(rate), 16, cfg.stepSize);
    db.setBeatsPerBar(kBeatsPerBar);
    for (size_t start = 0; start + cfg.stepSize <= audio.size(); start += cfg.stepSize) db.pushAudioBlock(&audio[start]);
    size_t length = 0;
    const float* low = db.getBufferedAudio(length);
    std::vector<int> downbeats;
    db.findDownBeats(low, length, beats, downbeats);
    const int first = downbeats.empty() ? 0 : downbeats.front();
    for (size_t i = 0; i < beats.size(); ++i)
      std::printf("%.3f\t%d\n", beats[i] * cfg.stepSize / rate, static_cast<int>((i + kBeatsPerBar - first % kBeatsPerBar) % kBeatsPerBar) + 1);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qm_beats: %s\n", e.what());
    return 2;
  }
  return 0;
}
