// The onset curve of the figures on generated clicks, and bad audio files.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include "offline/music/onset_curve.hpp"
#include "rt/audio/audio_file.hpp"
#include "rt/core/error.hpp"
#include "synth_audio.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

// A click track with a chord pad: a short decaying 880 Hz + 220 Hz burst on every beat.
std::vector<float> clicks(double bpm, double seconds, double first_beat, int rate = 22050) {
  std::vector<float> s(static_cast<size_t>(seconds * rate), 0.0f);
  for (size_t i = 0; i < s.size(); ++i)
    s[i] = 0.02f * static_cast<float>(std::sin(2 * std::numbers::pi * 261.6 * i / rate));  // quiet held C4
  for (double t = first_beat; t < seconds; t += 60.0 / bpm) {
    const auto start = static_cast<size_t>(t * rate);
    for (size_t i = 0; i < static_cast<size_t>(0.08 * rate) && start + i < s.size(); ++i) {
      const double e = std::exp(-static_cast<double>(i) / (0.015 * rate));
      s[start + i] += static_cast<float>(0.5 * e * (std::sin(2 * std::numbers::pi * 880 * i / rate) + std::sin(2 * std::numbers::pi * 220 * i / rate)));
    }
  }
  return s;
}

TEST(Onsets, PeakAtEachClick) {
  const auto s = clicks(120, 6, 0.5);
  const auto oc = onset_curve_of_samples(s);
  // The strongest onset frame near each click lies within 25 ms of it.
  for (double t = 0.5; t < 5.5; t += 0.5) {
    int best = -1;
    for (int i = 0; i < static_cast<int>(oc.d.size()); ++i) {
      const double ti = oc.time_offset + i / oc.frame_rate;
      if (std::abs(ti - t) < 0.15 && (best < 0 || oc.d[static_cast<size_t>(i)] > oc.d[static_cast<size_t>(best)])) best = i;
    }
    ASSERT_GE(best, 0);
    EXPECT_NEAR(oc.time_offset + best / oc.frame_rate, t, 0.025) << "click at " << t;
  }
}

TEST(AudioFile, BadFilesAreClearErrors) {
  const auto dir = test::temp_dir("audio");
  test::write_text(dir / "empty.wav", "");
  test::write_text(dir / "text.wav", "this is not a wav file, it is text of some length...");
  std::vector<float> tone(8000);
  for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.3f * static_cast<float>(std::sin(0.05 * static_cast<double>(i)));
  write_wav_mono((dir / "ok.wav").string(), tone, 16000);
  const std::string ok = test::read_text(dir / "ok.wav");
  test::write_text(dir / "header.wav", ok.substr(0, 30));
  for (const char* f : {"empty.wav", "text.wav", "header.wav", "missing.wav"})
    EXPECT_THROW(AudioFileReader((dir / f).string(), 22050), InputError) << f;
  // A good file resamples to the analysis rate.
  const auto back = read_audio_mono((dir / "ok.wav").string(), 22050);
  EXPECT_NEAR(static_cast<double>(back.size()), 8000 * 22050.0 / 16000, 64);
  const auto r = test::run_d2m("beats " + (dir / "text.wav").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("text.wav"), std::string::npos) << r.output;
}

// Found by the audio reader's fuzzer: 82 bytes of WAV whose LIST chunk claims 4 GB. libsndfile refuses it
// and FFmpeg, asked next, zeroed 1.9 GB for the chunk over 5 s before giving up.
TEST(AudioFile, AChunkClaimingGigabytesIsRefusedQuicklyInLittleMemory) {
  const auto dir = test::temp_dir("audio-claim");
  const unsigned char bytes[] = {
      'R', 'I', 'F', 'F', 0xe6, 0x0f, 0, 0, 'W', 'A', 'V', 'E', 'f', 'm', 't', ' ', 0x10, 0, 0, 0, 1, 0, 1, 0, 0x40, 0x1f, 0x49, 0x46,
      0x80, 0x3e, 0, 0, 2, 0, 0x10, 0, 'L', 'I', 'S', 'T', 0x1a, 0, 0, 0xff, 'I', 'N', 'F', 'O', 'I', 'S', 'F', 'T', 0x0e, 0, 0, 0,
      'L', 'a', 'v', 'f', '5', '9', '.', '2', '7', '.', '1', '0', '0', 0, 'd', 'a', 't', 'a', 's', 's', 's', 's', 'D', '4', 4, 0};
  test::write_text(dir / "claim.wav", std::string(reinterpret_cast<const char*>(bytes), sizeof bytes));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(AudioFileReader((dir / "claim.wav").string(), 22050), InputError);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  EXPECT_LT(took, 1.0);
  EXPECT_LT(ru.ru_maxrss, 500 * 1024) << "peak RSS in KB (each test runs in its own process under ctest)";
  std::filesystem::remove_all(dir);
}

// Also found by the audio fuzzer: 205 bytes of WAV with a LIST chunk claiming 4 GB on which libsndfile's
// sf_open did not return for minutes. Chunks before the audio must fit in the file.
TEST(AudioFile, AChunkLongerThanTheFileIsRefusedBeforeLibsndfileWalksIt) {
  const auto dir = test::temp_dir("audio-walk");
  const unsigned char bytes[] = {82, 73, 70, 70, 230, 15, 0, 0, 87, 65, 86, 69, 102, 109, 116, 32, 16, 0, 0, 0, 1, 0, 129, 0, 64, 31, 0, 0, 128, 62, 0, 0, 2, 0, 61, 0, 76, 73, 83, 84, 26, 0, 0, 255, 255, 255, 251, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 191, 255, 255, 255, 255, 255, 255, 255, 255, 255, 223, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 0, 73, 78, 70, 79, 73, 83, 70, 84, 14, 0, 0, 0, 76, 97, 118, 102, 50, 57, 48, 46, 55, 46, 48, 49, 50, 0, 100, 97, 116, 97, 160, 0, 0, 0, 0};
  test::write_text(dir / "walk.wav", std::string(reinterpret_cast<const char*>(bytes), sizeof bytes));
  const auto t0 = std::chrono::steady_clock::now();
  try {
    AudioFileReader((dir / "walk.wav").string(), 22050);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'LIST' chunk claims 4278190106 bytes"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  std::filesystem::remove_all(dir);
}

// The audio fuzzer's fourth find: 83 bytes of WAV whose LIST chunk (26 bytes, so it fits the file) holds
// an INFO entry claiming 4 GB; libsndfile's sf_open did not return for over ten minutes.
TEST(AudioFile, AListEntryLongerThanItsListIsRefusedBeforeLibsndfileWalksIt) {
  const auto dir = test::temp_dir("audio-list");
  const unsigned char bytes[] = {82, 73, 70, 70, 230, 15, 0, 0, 87, 65, 86, 69, 102, 109, 116, 32, 16, 0, 0, 0, 1, 0, 1, 0, 100, 97, 116, 97,
                                 32, 58, 32, 2, 0, 0, 16, 0, 76, 73, 83, 84, 26, 0, 0, 0, 73, 78, 70, 79, 73, 106, 70, 84, 248, 255, 255, 255,
                                 14, 0, 0, 0, 76, 97, 118, 102, 50, 48, 46, 50, 55, 46, 49, 48, 48, 0, 100, 97, 116, 97, 0, 0, 16, 0, 142};
  test::write_text(dir / "list.wav", std::string(reinterpret_cast<const char*>(bytes), sizeof bytes));
  const auto t0 = std::chrono::steady_clock::now();
  try {
    AudioFileReader((dir / "list.wav").string(), 22050);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'IjFT' entry claims 4294967288 bytes"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  // A well-formed LIST (what FFmpeg writes: an INFO software entry) still reads.
  const std::string wav = (dir / "tagged.wav").string();
  ASSERT_EQ(test::run_shell("ffmpeg -loglevel error -y -f lavfi -i sine=frequency=440:duration=0.5 -metadata title=odd " + wav).exit_code, 0);
  EXPECT_GT(read_audio_mono(wav, 22050).size(), 10000u);
  std::filesystem::remove_all(dir);
}

// Found by the audio fuzzer too: a stream whose sample format changes mid-way crashed FFmpeg's converter,
// which was set up for the first one.
TEST(AudioFile, AStreamWhoseFormatChangesMidWayIsAClearError) {
  const auto dir = test::temp_dir("audio-format");
  const unsigned char bytes[] = {73, 68, 51, 4, 0, 0, 0, 0, 0, 35, 84, 83, 83, 69, 0, 0, 0, 0, 0, 0, 255, 227, 69, 0, 0, 0, 0, 0, 0, 255, 227, 56, 192, 0, 0, 0, 0, 0, 0, 0, 0, 0, 73, 110, 102, 111, 0, 0, 248, 15, 0, 0, 199, 199, 199, 199, 199, 199, 199, 199, 199, 199, 199, 227, 227, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 0, 0, 0, 0, 0, 0, 0, 38, 0, 0, 0, 0, 255, 227, 24, 196, 0, 0, 0, 3, 0, 65, 0, 76, 0, 0, 77, 72, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 59, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 118, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 0, 0, 0, 0, 0, 0, 0, 38, 0, 0, 0, 0, 255, 227, 24, 196, 0, 0, 0, 3, 72, 0, 0, 0, 0, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 78, 70, 79, 73, 83, 70, 24, 196, 59, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 118, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 126, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 196, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 0, 0, 0, 0, 0, 0, 0, 1, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 177, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 196, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 0, 0, 0, 0, 0, 0, 0, 38, 0, 0, 0, 0, 255, 227, 24, 196, 0, 0, 0, 3, 72, 0, 0, 0, 0, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 59, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 118, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 126, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 0, 0, 0, 0, 0, 0, 0, 38, 0, 0, 0, 0, 255, 227, 24, 196, 0, 0, 0, 3, 72, 0, 0, 0, 0, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 59, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 69, 82, 82, 79, 82, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 118, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 72, 0, 0, 0, 0, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 111, 99, 104, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 255, 255, 255, 255, 255, 255, 255, 0, 0, 0, 0, 76, 97, 118, 99, 53, 57, 46, 51, 55, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 196, 196, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 92, 0, 0, 0, 0, 0, 0, 0, 38, 0, 0, 0, 0, 255, 227, 24, 196, 0, 0, 0, 3, 72, 0, 0, 0, 0, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 48, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 255, 227, 24, 0, 0, 0, 0, 0, 0, 0, 0, 0, 196, 59, 0, 0, 3, 72, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 85, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 85, 85, 85, 85, 85, 85, 76, 65, 77, 69, 51, 46, 49, 48, 0, 0, 0, 0, 0, 0};
  test::write_text(dir / "changes", std::string(reinterpret_cast<const char*>(bytes), sizeof bytes));
  EXPECT_THROW(read_audio_mono((dir / "changes").string(), 22050), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace d2m
