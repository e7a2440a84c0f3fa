// Structure, intensity and the analyze command on the generated demo song, whose form is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "offline/music/bar_structure.hpp"
#include "offline/music/demo_song.hpp"
#include "offline/music/music_analysis.hpp"
#include "offline/music/select_ranks.hpp"
#include "offline/music/structure.hpp"
#include "rt/audio/audio_file.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

// The structure's threshold and median: both ways of selecting them (a copy for a short song, two
// counting passes for a long one) give what std::nth_element gives, ties and zeros included.
TEST(SelectRanks, CopyAndCountingPassesAgreeWithNthElement) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t n : {1u, 2u, 17u, 5000u, 200000u}) {
    std::vector<float> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = i % 7 == 0 ? 0.0f : i % 5 == 0 ? 0.5f : u(rng) * u(rng);
    const std::array<size_t, 2> k = {std::min(n - 1, static_cast<size_t>(0.85 * static_cast<double>(n))), n / 2};
    std::array<float, 2> want{};
    for (int r = 0; r < 2; ++r) {
      std::vector<float> w = v;
      std::nth_element(w.begin(), w.begin() + static_cast<long>(k[r]), w.end());
      want[r] = w[k[r]];
    }
    const auto visit = [&](auto&& f) {
      for (float x : v) f(x);
    };
    EXPECT_EQ(select_ranks(visit, n, k, n), want) << n << " values, copied";
    EXPECT_EQ(select_ranks(visit, n, k, 0), want) << n << " values, counted";
  }
}

// Harmonic spectrum (in semitone bins) of one note: harmonics at +12, +19, +24, +28 with given weights.
std::vector<float> note_spectrum(int bins, int root, const std::vector<float>& harmonics) {
  std::vector<float> v(static_cast<size_t>(bins), 0.0f);
  const int offsets[] = {0, 12, 19, 24, 28};
  for (size_t h = 0; h < harmonics.size() && h < 5; ++h)
    if (root + offsets[h] < bins) v[static_cast<size_t>(root + offsets[h])] += harmonics[h];
  return v;
}

TEST(Structure, TimbreRobustDistanceSeesThroughHarmonicWeights) {
  const auto piano = note_spectrum(37, 5, {1.0f, 0.5f, 0.3f, 0.2f, 0.1f});
  const auto organ = note_spectrum(37, 5, {0.6f, 1.0f, 0.1f, 0.7f, 0.05f});
  const auto other_note = note_spectrum(37, 9, {1.0f, 0.5f, 0.3f, 0.2f, 0.1f});
  const double same_note = timbre_robust_distance(piano.data(), organ.data(), 37);
  const double different = timbre_robust_distance(piano.data(), other_note.data(), 37);
  EXPECT_LT(same_note * 3, different);
  EXPECT_NEAR(timbre_robust_distance(piano.data(), piano.data(), 37), 0.0, 1e-12);
}

// Eq. 5 summed lag by lag, as the paper writes it, against the library's shortcut.
TEST(Structure, TimbreRobustDistanceIsEquationFive) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<float> x(37), y(37);
    for (auto& v : x) v = u(rng) * u(rng);
    for (auto& v : y) v = u(rng) * u(rng);
    double nx = 0, ny = 0;
    for (int n = 0; n < 37; ++n) nx += double(x[n]) * x[n], ny += double(y[n]) * y[n];
    std::vector<double> dv(37);
    for (int n = 0; n < 37; ++n) dv[n] = std::abs(x[n] / std::sqrt(nx) - y[n] / std::sqrt(ny));
    double d = 0;
    for (int m = 0; m < 37; ++m) {
      double r = 0;
      for (int n = 0; n + m < 37; ++n) r += dv[n + m] * dv[n];
      const bool harmonic = m == 0 || m == 12 || m == 19 || m == 24 || m == 29;
      d += (harmonic ? 0.05 : 1.0) * r;
    }
    EXPECT_NEAR(timbre_robust_distance(x.data(), y.data(), 37), d, 1e-5 * d) << trial;
  }
}

// Bars of four beats in the order A B A C A B', where B' changes one beat of B, then a bar of three
// that copies A's first three beats: the A's share a label, B' and the short bar repeat nothing.
TEST(BarStructure, ExactRepeatsShareALabelAndAChangedOrShorterBarDoesNot) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const auto beat_frame = [&] {
    std::vector<float> v(37);
    for (auto& x : v) x = u(rng) * u(rng);
    return v;
  };
  std::vector<std::vector<float>> a(4), b(4), c(4);
  for (auto* p : {&a, &b, &c})
    for (auto& f : *p) f = beat_frame();
  auto b_changed = b;
  b_changed[2] = beat_frame();
  const std::vector<std::vector<std::vector<float>>> bars = {a, b, a, c, a, b_changed, {a[0], a[1], a[2]}};
  std::vector<float> frames;
  std::vector<int> beat_in_bar;
  for (const auto& bar : bars)
    for (size_t k = 0; k < bar.size(); ++k) {
      for (float x : bar[k]) frames.push_back(x * (1.0f + 0.01f * (u(rng) - 0.5f)));  // a little noise on every repeat
      beat_in_bar.push_back(static_cast<int>(k) + 1);
    }
  beat_in_bar.push_back(1);  // the beat that closes the last interval
  const BarStructure s = find_bar_structure(analyze_structure(frames, 37), beat_in_bar);
  ASSERT_EQ(s.bars.size(), bars.size());
  std::vector<int> labels;
  for (const auto& bar : s.bars) labels.push_back(bar.label);
  EXPECT_EQ(labels, (std::vector<int>{0, 1, 0, 2, 0, 3, 4}));
  EXPECT_EQ(s.bars[2].repeats, 0);
  EXPECT_TRUE(s.bars[4].repeats == 0 || s.bars[4].repeats == 2) << s.bars[4].repeats;
  for (size_t k : {0u, 1u, 3u, 5u, 6u}) EXPECT_EQ(s.bars[k].repeats, -1) << k;
  EXPECT_EQ(s.bars[6].start, 24);
  EXPECT_EQ(s.bars[6].end, 27);
}

// Fifty bars of random spectra, none repeated: Otsu alone would call the nearer half of them repeats.
TEST(BarStructure, ASongThatNeverRepeatsHasNoRepeats) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> frames;
  std::vector<int> beat_in_bar;
  for (int beat = 0; beat < 200; ++beat) {
    for (int k = 0; k < 37; ++k) frames.push_back(u(rng) * u(rng));
    beat_in_bar.push_back(beat % 4 + 1);
  }
  beat_in_bar.push_back(1);
  const BarStructure s = find_bar_structure(analyze_structure(frames, 37), beat_in_bar);
  ASSERT_EQ(s.bars.size(), 50u);
  for (const auto& b : s.bars) EXPECT_EQ(b.repeats, -1);
  const BarStructure unbounded = find_bar_structure(analyze_structure(frames, 37), beat_in_bar, 1.0);
  EXPECT_GT(std::count_if(unbounded.bars.begin(), unbounded.bars.end(), [](const auto& b) { return b.repeats >= 0; }), 5);
}

TEST(BarStructure, OtsuCutsBetweenTwoClustersWhateverTheirSizes) {
  std::vector<double> v = {5.1, 0.1, 4.9, 0.2, 5.0, 0.15, 5.2, 4.8, 5.05};
  const double cut = otsu_cut(v);
  EXPECT_GT(cut, 0.2);
  EXPECT_LT(cut, 4.8);
  EXPECT_TRUE(std::is_sorted(v.begin(), v.end()));
  std::vector<double> one_apart = {1.0, 1.0, 1.0, 9.0};
  EXPECT_DOUBLE_EQ(otsu_cut(one_apart), 5.0);
}

TEST(Intensity, PeakLevelIsInDecibels) {
  const auto a = note_spectrum(37, 14, {1.0f, 0.5f});
  auto b = a;
  for (auto& v : b) v *= 10.0f;
  EXPECT_NEAR(peak_level_db(b.data(), 37, 12, 36) - peak_level_db(a.data(), 37, 12, 36), 20.0, 1e-6);
  // Only peaks count: a flat shoulder next to a peak adds nothing.
  auto c = a;
  c[13] = 0.5f;
  EXPECT_NEAR(peak_level_db(c.data(), 37, 12, 36), peak_level_db(a.data(), 37, 12, 36), 1e-9);
}

class DemoSongStructure : public ::testing::TestWithParam<std::pair<double, std::uint32_t>> {};

// Phrase A on piano, then strings, then organ, with B between: the A's share a label, the B's share
// another, and every segment boundary falls within a beat of a section boundary.
TEST_P(DemoSongStructure, RepeatsAcrossTimbresAreLabelledAlike) {
  const auto [bpm, seed] = GetParam();
  DemoSongSpec spec;
  spec.bpm = bpm;
  spec.seed = seed;
  const DemoSong song = generate_demo_song(spec);
  const auto dir = test::temp_dir("structure");
  const auto wav = (dir / "song.wav").string();
  write_demo_song(wav, song);
  const MusicAnalysis a = analyze_music(wav);
  ASSERT_FALSE(a.silent);
  ASSERT_EQ(a.segments.size(), song.sections.size());
  const double beat = 60.0 / bpm;
  for (size_t i = 0; i < song.sections.size(); ++i) {
    if (i > 0) {
      EXPECT_NEAR(a.segments[i].start_s, song.sections[i].start_s, beat + 0.02) << i;  // a beat, and the beats' own jitter
    }
    for (size_t j = 0; j < i; ++j)
      EXPECT_EQ(a.segments[i].label == a.segments[j].label, song.sections[i].label == song.sections[j].label) << i << " " << j;
  }
  EXPECT_NEAR(a.tempo_bpm, bpm, bpm * 0.03);
  // Bars of four, every fourth beat a downbeat. Which beat opens the bar is not asserted: this song
  // marks its bars only by a quiet pad's chord change, its kick and bass play on 1 and 3 alike, and the
  // built-in model puts the bar line on beat 3 at some tempi. Downbeat accuracy on real music is measured
  // by bench/beat_accuracy.sh.
  EXPECT_EQ(a.meter, 4);
  ASSERT_GE(a.downbeats.size(), song.beats.size() / 4 - 1);
  int bars = 0, regular = 0;
  for (size_t k = 0; k + 4 < a.beats.size(); ++k)
    if (a.beat_in_bar[k] == 1) ++bars, regular += a.beat_in_bar[k + 4] == 1;
  EXPECT_GE(regular, bars * 8 / 10);  // the path may change meter for a bar where the evidence is thin
}

INSTANTIATE_TEST_SUITE_P(TempiSeeds, DemoSongStructure,
                         ::testing::Values(std::make_pair(120.0, 1u), std::make_pair(100.0, 7u), std::make_pair(135.0, 3u)));

TEST(Analyze, JsonHasEveryFieldAndSilenceIsSaid) {
  const auto dir = test::temp_dir("analyze");
  ASSERT_EQ(test::run_d2m("demo-song -o " + (dir / "s.wav").string()).exit_code, 0);
  const auto r = test::run_d2m("analyze " + (dir / "s.wav").string() + " --json " + (dir / "a.json").string() + " --plots " +
                               (dir / "plots").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::read_text(dir / "a.json"));
  for (const char* k : {"duration_s", "sample_rate", "tempo_bpm", "beats", "downbeats", "segments", "intensity_curve"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["sample_rate"], 44100);
  EXPECT_GT(j["beats"].size(), 70u);
  EXPECT_TRUE(j["segments"][0].contains("intensity_db"));
  ASSERT_GE(j["bars"].size(), 15u);  // 40 s at 120 bpm in bars of four
  for (size_t b = 0; b < j["bars"].size(); ++b) {
    const int rep = j["bars"][b]["repeats"];
    EXPECT_LT(rep, static_cast<int>(b));
    if (rep >= 0) {
      EXPECT_EQ(j["bars"][b]["label"], j["bars"][static_cast<size_t>(rep)]["label"]);
    }
  }
  EXPECT_GT(j["intensity_curve"]["values"].size(), 100u);
  for (const char* png : {"similarity.png", "time_lag.png", "time_lag_filtered.png", "repetitions.png", "onsets.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / "plots" / png)) << png;

  write_wav_mono((dir / "silence.wav").string(), std::vector<float>(44100 * 3, 0.0f), 44100);
  const auto s = test::run_d2m("analyze " + (dir / "silence.wav").string() + " --json " + (dir / "q.json").string());
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const auto q = nlohmann::json::parse(test::read_text(dir / "q.json"));
  EXPECT_TRUE(q["silent"].get<bool>());
  EXPECT_TRUE(q["beats"].empty());
  EXPECT_NE(s.output.find("no beats"), std::string::npos) << s.output;
}

}  // namespace
}  // namespace d2m
