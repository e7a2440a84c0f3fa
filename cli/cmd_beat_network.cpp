// d2m beat-network: what the beat network's training (scripts/beat_network/) needs from d2m itself, so
// that it learns from exactly the spectrogram d2m computes and is checked against d2m's forward pass.
//   features SONG -o S.npy         the log-magnitude spectrogram (frames x bands), its timing on stdout
//   activations (SONG | --spectrogram S.npy) [--network W | --live] -o A.npy   the network's output
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "offline/music/bar_beat_tracker.hpp"
#include "offline/formats/npy.hpp"
#include "rt/beat/beat_network.hpp"

namespace d2m::cli {

void add_beat_network(CLI::App& app) {
  auto* cmd = app.add_subcommand("beat-network", "The beat network's spectrogram and activations (for its training script)");
  cmd->require_subcommand(1);
  auto* feat = cmd->add_subcommand("features", "Write the log-magnitude spectrogram the beat network reads, as .npy (frames x bands)");
  static std::string song, out, spectrogram, network;
  static bool live = false, stream = false;
  feat->add_option("song", song, "Audio file")->required();
  feat->add_option("-o,--output", out, ".npy file to write")->required();
  feat->callback([] {
    const FluxFeatures f = flux_features_of_file(song);
    write_npy(out, f.spectrogram.data(), static_cast<long>(f.frames.size()), f.bands);
    std::printf("{\"frames\": %zu, \"bands\": %d, \"frame_rate\": %.9g, \"time_offset\": %.9g}\n", f.frames.size(), f.bands, f.frame_rate, f.time_offset);
  });
  auto* act = cmd->add_subcommand("activations", "Write the beat network's (no beat, beat, downbeat) probabilities per frame, as .npy");
  act->add_option("song", song, "Audio file (or give --spectrogram)");
  act->add_option("--spectrogram", spectrogram, "A spectrogram from `d2m beat-network features` instead of a song");
  act->add_option("--network", network, "A network written by scripts/beat_network/train.py (default: the built-in offline one)");
  act->add_flag("--live", live, "The built-in live (causal) network");
  act->add_flag("--stream", stream, "Run a causal network frame by frame, as the live tracker does");
  act->add_option("-o,--output", out, ".npy file to write")->required();
  act->callback([] {
    if (song.empty() == spectrogram.empty()) throw InputError("give a song or --spectrogram, not both or neither");
    const BeatNetwork loaded = network.empty() ? BeatNetwork() : BeatNetwork::load(network);
    const BeatNetwork& net = !network.empty() ? loaded : live ? BeatNetwork::builtin_live() : BeatNetwork::builtin_offline();
    NpyMatrix s;
    if (!spectrogram.empty()) s = read_npy(spectrogram);
    else {
      FluxFeatures f = flux_features_of_file(song);
      s.rows = static_cast<long>(f.frames.size()), s.cols = f.bands, s.data = std::move(f.spectrogram);
    }
    if (s.cols != net.bands())
      throw InputError("the spectrogram has " + std::to_string(s.cols) + " bands and the network reads " + std::to_string(net.bands()));
    std::vector<float> a;
    if (stream) {
      BeatNetworkStream st(net);
      a.resize(static_cast<size_t>(s.rows) * BeatNetwork::kOutputs);
      for (long t = 0; t < s.rows; ++t) st.process(&s.data[static_cast<size_t>(t * s.cols)], &a[static_cast<size_t>(t) * BeatNetwork::kOutputs]);
    } else {
      a = beat_activations(net, s.data.data(), static_cast<int>(s.rows));
    }
    write_npy(out, a.data(), s.rows, BeatNetwork::kOutputs);
  });
}

}  // namespace d2m::cli
