#pragma once
// The built-in demo song: drums, bass, chords and a melody on a known beat grid, with known repeats.
// Its phrase A is played on piano, then strings, then organ, with phrase B between, so the structure
// analysis has a timbre-robust repetition to find. Writes the ground truth beside the audio.
#include <cstdint>
#include <string>
#include <vector>

namespace d2m {

enum class Timbre { Piano, Strings, Organ };

struct DemoSongSpec {
  double bpm = 120.0;
  std::uint32_t seed = 1;
  int rate = 44100;
  int bars_per_phrase = 4;
  // The form: phrase letter and timbre for each section.
  std::vector<std::pair<char, Timbre>> form = {
      {'A', Timbre::Piano}, {'B', Timbre::Piano}, {'A', Timbre::Strings}, {'B', Timbre::Piano}, {'A', Timbre::Organ}};
};

struct DemoSong {
  std::vector<float> samples;  // mono, at spec.rate
  int rate = 44100;
  double lead_in_s = 0.5;      // silence before the first beat
  std::vector<double> beats;   // seconds
  std::vector<int> beat_in_bar;  // 1 = downbeat
  struct Section {
    char label;
    Timbre timbre;
    double start_s, end_s;
  };
  std::vector<Section> sections;
};

DemoSong generate_demo_song(const DemoSongSpec& spec);

// Writes SONG.wav plus SONG.beats ("time<TAB>position" lines), SONG.bars ("bar start label" lines,
// label = phrase letter and bar within the phrase) and SONG.json, each atomically.
void write_demo_song(const std::string& wav_path, const DemoSong& song);

}  // namespace d2m
