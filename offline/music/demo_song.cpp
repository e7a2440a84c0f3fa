#include "demo_song.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <map>
#include <random>

#include "rt/core/atomic_file.hpp"
#include "rt/audio/audio_file.hpp"

namespace d2m {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double midi_hz(int note) { return 440.0 * std::pow(2.0, (note - 69) / 12.0); }

// One note of a timbre added into `out`: the timbres differ in their harmonic weights and envelopes,
// which is what the timbre-robust distance has to see through.
void add_note(std::vector<float>& out, int rate, double t0, double dur, int midi, double gain, Timbre timbre) {
  static constexpr double piano[] = {1.0, 0.5, 0.33, 0.25, 0.2, 0.16};
  static constexpr double strings[] = {1.0, 0.8, 0.6, 0.5, 0.4, 0.3};
  static constexpr double organ[] = {1.0, 1.0, 0.1, 0.7, 0.05, 0.05};
  const double* h = timbre == Timbre::Piano ? piano : timbre == Timbre::Strings ? strings : organ;
  const double f = midi_hz(midi);
  const auto a = static_cast<size_t>(t0 * rate);
  const auto n = static_cast<size_t>(dur * rate);
  for (size_t i = 0; i < n && a + i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    double env;
    if (timbre == Timbre::Piano) env = std::exp(-3.0 * t) * std::min(1.0, t / 0.005);
    else if (timbre == Timbre::Strings) env = std::min(1.0, t / 0.08);
    else env = std::min(1.0, t / 0.01);
    env *= std::min(1.0, (dur - t) / 0.03);  // release
    double s = 0;
    for (int k = 0; k < 6; ++k) s += h[k] * std::sin(kTwoPi * f * (k + 1) * t);
    out[a + i] += static_cast<float>(gain * env * s);
  }
}

void add_kick(std::vector<float>& out, int rate, double t0) {
  const auto a = static_cast<size_t>(t0 * rate);
  double phase = 0;
  for (size_t i = 0; i < static_cast<size_t>(0.25 * rate) && a + i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    phase += kTwoPi * (50.0 + 100.0 * std::exp(-t * 30.0)) / rate;
    out[a + i] += static_cast<float>(0.6 * std::exp(-t * 12.0) * std::sin(phase));
  }
}

void add_noise_hit(std::vector<float>& out, int rate, double t0, double decay, double gain, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const auto a = static_cast<size_t>(t0 * rate);
  double lp = 0;
  for (size_t i = 0; i < static_cast<size_t>(0.2 * rate) && a + i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double x = u(rng);
    lp = 0.7 * lp + 0.3 * x;
    out[a + i] += static_cast<float>(gain * std::exp(-t / decay) * (decay > 0.05 ? lp + 0.3 * std::sin(kTwoPi * 190 * t) : x - lp));
  }
}

// A phrase's notes: per bar a chord (MIDI roots) and a melody of 8 eighth notes, drawn from the seed.
struct Phrase {
  std::vector<std::vector<int>> chords;  // per bar
  std::vector<std::vector<int>> melody;  // per bar, 8 notes (0 = rest)
};

Phrase make_phrase(char letter, int bars, std::mt19937& rng) {
  // A and B use different progressions so that they differ in every bar.
  static const std::vector<std::vector<int>> prog_a = {{60, 64, 67}, {57, 60, 64}, {53, 57, 60}, {55, 59, 62}};
  static const std::vector<std::vector<int>> prog_b = {{62, 65, 69}, {58, 62, 65}, {63, 67, 70}, {56, 60, 63}};
  const auto& prog = letter == 'A' ? prog_a : prog_b;
  Phrase p;
  for (int b = 0; b < bars; ++b) {
    const auto& chord = prog[static_cast<size_t>(b) % prog.size()];
    p.chords.push_back(chord);
    std::vector<int> mel;
    for (int e = 0; e < 8; ++e) {
      const int pick = static_cast<int>(rng() % 5);
      mel.push_back(pick == 4 ? 0 : chord[static_cast<size_t>(pick % 3)] + 12 + (pick == 3 ? 2 : 0));
    }
    p.melody.push_back(mel);
  }
  return p;
}

}  // namespace

DemoSong generate_demo_song(const DemoSongSpec& spec) {
  DemoSong song;
  song.rate = spec.rate;
  std::mt19937 rng(spec.seed);
  const double beat = 60.0 / spec.bpm;
  const double bar = 4 * beat;
  std::map<char, Phrase> phrases;
  for (const auto& [letter, timbre] : spec.form)
    if (!phrases.count(letter)) phrases[letter] = make_phrase(letter, spec.bars_per_phrase, rng);
  const double total = song.lead_in_s + spec.form.size() * spec.bars_per_phrase * bar + 1.0;
  song.samples.assign(static_cast<size_t>(total * spec.rate), 0.0f);
  double t = song.lead_in_s;
  for (const auto& [letter, timbre] : spec.form) {
    const Phrase& ph = phrases[letter];
    song.sections.push_back({letter, timbre, t, t + spec.bars_per_phrase * bar});
    for (int b = 0; b < spec.bars_per_phrase; ++b) {
      const double tb = t + b * bar;
      for (int q = 0; q < 4; ++q) {
        song.beats.push_back(tb + q * beat);
        song.beat_in_bar.push_back(q + 1);
        if (q % 2 == 0) add_kick(song.samples, spec.rate, tb + q * beat);
        else add_noise_hit(song.samples, spec.rate, tb + q * beat, 0.12, 0.35, rng);  // snare
      }
      for (int e = 0; e < 8; ++e) add_noise_hit(song.samples, spec.rate, tb + e * beat / 2, 0.02, 0.12, rng);  // hat
      const auto& chord = ph.chords[static_cast<size_t>(b)];
      add_note(song.samples, spec.rate, tb, bar * 0.5, chord[0] - 24, 0.25, Timbre::Piano);  // bass
      add_note(song.samples, spec.rate, tb + bar * 0.5, bar * 0.5, chord[0] - 24, 0.25, Timbre::Piano);
      for (int n : chord) add_note(song.samples, spec.rate, tb, bar, n, 0.06, timbre);
      for (int e = 0; e < 8; ++e) {
        const int m = ph.melody[static_cast<size_t>(b)][static_cast<size_t>(e)];
        if (m) add_note(song.samples, spec.rate, tb + e * beat / 2, beat / 2, m, 0.08, timbre);
      }
    }
    t += spec.bars_per_phrase * bar;
  }
  float peak = 0;
  for (float s : song.samples) peak = std::max(peak, std::abs(s));
  if (peak > 0)
    for (float& s : song.samples) s *= 0.9f / peak;
  return song;
}

void write_demo_song(const std::string& wav_path, const DemoSong& song) {
  const std::filesystem::path base = std::filesystem::path(wav_path).replace_extension();
  write_wav_mono(wav_path, song.samples, song.rate);
  write_file_atomically(base.string() + ".beats", [&](std::ostream& o) {
    char line[64];
    for (size_t i = 0; i < song.beats.size(); ++i) {
      std::snprintf(line, sizeof line, "%.4f\t%d\n", song.beats[i], song.beat_in_bar[i]);
      o << line;
    }
  });
  write_file_atomically(base.string() + ".bars", [&](std::ostream& o) {
    o << "# bar\tstart_s\tlabel (phrase letter and bar within the phrase; same label = same notes)\n";
    int bar = 1;
    for (size_t i = 0; i < song.beats.size(); ++i) {
      if (song.beat_in_bar[i] != 1) continue;
      for (const auto& s : song.sections)
        if (song.beats[i] >= s.start_s - 1e-6 && song.beats[i] < s.end_s - 1e-6) {
          const int within = static_cast<int>(std::lround((song.beats[i] - s.start_s) / (song.beats[4] - song.beats[0])));
          char line[96];
          std::snprintf(line, sizeof line, "%d\t%.4f\t%c%d\n", bar++, song.beats[i], s.label, within + 1);
          o << line;
        }
    }
  });
  nlohmann::ordered_json j;
  j["sample_rate"] = song.rate;
  j["duration_s"] = static_cast<double>(song.samples.size()) / song.rate;
  j["bpm"] = 60.0 / (song.beats[1] - song.beats[0]);
  for (const auto& s : song.sections)
    j["sections"].push_back({{"label", std::string(1, s.label)},
                             {"timbre", s.timbre == Timbre::Piano ? "piano" : s.timbre == Timbre::Strings ? "strings" : "organ"},
                             {"start_s", s.start_s},
                             {"end_s", s.end_s}});
  write_file_atomically(base.string() + ".json", [&](std::ostream& o) { o << j.dump(1) << '\n'; });
}

}  // namespace d2m
