// d2m beats SONG: one beat time in seconds per line (offline Viterbi, or the causal live tracker).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "commands.hpp"
#include "tempo_range.hpp"
#include "offline/music/bar_beat_tracker.hpp"
#include "rt/audio/audio_file.hpp"
#include "rt/beat/online_bar_tracker.hpp"
#include "rt/live/live_analyzer.hpp"

namespace d2m::cli {

void add_beats(CLI::App& app) {
  auto* cmd = app.add_subcommand("beats", "Print the beat times of a song, one per line, in seconds");
  static std::string song, model_path, network_path;
  static bool online = false, bars = false, flux_model = false;
  static std::string bars_from;
  static double network_weight = 0;
  static BarPointerConfig bar_cfg;
  cmd->add_option("song", song, "Audio file (WAV, FLAC, OGG, AIFF, MP3)")->required();
  cmd->add_flag("--online", online, "Run the causal live tracker in freewheel: each beat as committed before it happened");
  cmd->add_flag("--bars", bars, "Print each beat's place in its bar beside it (1 = downbeat)");
  cmd->add_option("--rhythm-model", model_path, "Hear the band flux through a rhythm model from `d2m rhythm-model train` instead of the beat network");
  cmd->add_flag("--flux-model", flux_model, "Hear the band flux through the built-in rhythm model instead of the beat network");
  cmd->add_option("--network", network_path, "A beat network from scripts/beat_network/train.py instead of the built-in one (causal for --online)");
  cmd->add_option("--network-weight", network_weight, "Scale of the network's log-likelihoods in the bar pointer (default 0.3 offline, 0.5 online)")
      ->check(CLI::Range(0.01, 10.0));
  cmd->add_option("--bars-from", bars_from,
                  "Offline, where the bars come from: downbeat (the network's downbeats and the spectral change at the beats; the default with the "
                  "network), song (the song's repetitions and chord changes; the default without) or path (the decoded path's own)")
      ->check(CLI::IsMember({"downbeat", "song", "path"}));
  cmd->add_option("--tempo-prior", bar_cfg.prior_weight, "Weight of the preferred-tempo prior at every beat (0: at the start only)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--lambda", bar_cfg.transition_lambda, "Tempo transition lambda: higher keeps the tempo steadier")->check(CLI::Range(1.0, 10000.0));
  cmd->add_option("--observation-weight", bar_cfg.observation_weight, "Scale of the observations' log-likelihoods")->check(CLI::Range(0.01, 10.0));
  add_tempo_range(cmd, bar_cfg.min_bpm, bar_cfg.max_bpm);
  static OnlineBarConfig online_cfg;
  cmd->add_option("--level-change-s", online_cfg.level_change_s, "With --online: how long a new tempo octave must lead before the tracker takes it")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  cmd->add_option("--meter-change-s", online_cfg.meter_change_s, "With --online: the same for a new meter")->check(CLI::Range(0.0, 60.0))->capture_default_str();
  cmd->add_option("--first-beat-mass", online_cfg.first_beat_mass, "With --online: the share of the posterior the tempo hypothesis must hold before the first beat")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->callback([] {
    check_tempo_range(bar_cfg.min_bpm, bar_cfg.max_bpm);
    const RhythmModel model = model_path.empty() ? RhythmModel::builtin() : RhythmModel::load(model_path);
    const bool use_network = model_path.empty() && !flux_model && (!network_path.empty() || BeatNetwork::has_builtin());
    const BeatNetwork loaded = network_path.empty() ? BeatNetwork() : BeatNetwork::load(network_path);
    const BeatNetwork* network = !use_network ? nullptr : !network_path.empty() ? &loaded : online ? &BeatNetwork::builtin_live() : &BeatNetwork::builtin_offline();
    auto print = [](double t, int in_bar) {
      if (bars) std::printf("%.3f\t%d\n", t, in_bar);
      else std::printf("%.3f\n", t);
    };
    if (online) {
      // The live engine's analysis, as `d2m live` runs it (silence gate included), on the file as fast
      // as it can be read.
      LiveAnalyzerConfig cfg;
      cfg.tracker = online_cfg;
      cfg.tracker.space = bar_cfg;
      cfg.tracker.network = network;
      if (network_weight > 0) cfg.tracker.network_weight = network_weight;
      cfg.input_rate = cfg.tracker.sample_rate;
      LiveEventQueue events;
      LiveAnalyzer live(cfg, events, model);
      AudioFileReader reader(song, cfg.input_rate);
      std::vector<float> hop(static_cast<size_t>(cfg.tracker.hop));
      MusicEvent e;
      size_t n = 0;
      for (;;) {
        const size_t got = reader.read(hop.data(), hop.size());
        if (got == 0) break;
        const float* channels[1] = {hop.data()};
        live.process(channels, 1, static_cast<int>(got));
        while (events.pop(e))
          if (e.kind == MusicEvent::Kind::Beat) print(e.time_s, e.beat_in_bar), ++n;
      }
      const OnlineBarTracker& tracker = live.tracker();
      std::fprintf(stderr, "%zu beats committed online, tempo %.1f bpm, %d beats a bar, %d level changes, latency %d samples\n", n,
                   tracker.bpm(), tracker.meter(), tracker.level_changes(), live.latency_samples());
      return;
    }
    const FluxFeatures features = flux_features_of_file(song);
    BeatObservations obs;
    obs.network = network;
    obs.model = &model;
    if (network_weight > 0) obs.network_weight = network_weight;
    obs.bars = bars_from == "path"       ? BeatObservations::Bars::path
               : bars_from == "song"     ? BeatObservations::Bars::song
               : bars_from == "downbeat" ? BeatObservations::Bars::downbeat
               : network                 ? BeatObservations::Bars::downbeat
                                         : BeatObservations::Bars::song;
    const BarBeats r = track_bar_beats(features, obs, bar_cfg);
    if (r.silent) {
      // Say which, and the level, so that a recording that is only very quiet is told apart from silence.
      if (features.rms == 0)
        std::fprintf(stderr, "d2m: %s: no beats: the signal is digital silence\n", song.c_str());
      else if (features.rms < kSilentRms)
        std::fprintf(stderr, "d2m: %s: no beats: the signal is silent (RMS %.0f dBFS; below %.0f dBFS counts as silence)\n", song.c_str(),
                     20 * std::log10(features.rms), 20 * std::log10(kSilentRms));
      else
        std::fprintf(stderr, "d2m: %s: no beats: the signal is too short or has no onsets\n", song.c_str());
      return;
    }
    for (size_t i = 0; i < r.beats.size(); ++i) print(r.beats[i], r.beat_in_bar[i]);
    std::fprintf(stderr, "%zu beats, tempo %.1f bpm, %d beats a bar\n", r.beats.size(), r.tempo_bpm, r.meter);
  });
}

}  // namespace d2m::cli
