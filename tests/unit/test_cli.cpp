// The d2m command as a user meets it: subcommands, --help, JSON output and exit codes.
#include <gtest/gtest.h>

#include <sndfile.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "offline/motion/procedural_dancer.hpp"
#include "rt/audio/audio_file.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "synth_audio.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

TEST(Cli, HelpOnEverySubcommandAndUsageErrors) {
  for (const char* sub : {"", "motion-db", "motion-db build", "motion-db info", "motion-plot", "builtin-library", "demo"}) {
    const auto r = test::run_d2m(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub << ": " << r.output;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub;
  }
  EXPECT_EQ(test::run_d2m("").exit_code, 2);
  // NaN passes a range check (every comparison with it is false): it must still be exit 2, said clearly.
  for (const char* rate : {"nan", "inf", "-5", "1e9"}) {
    const auto r = test::run_d2m(std::string("live --file ") + D2M_BINARY + " --headless --rate " + rate);  // any existing file: the rate is checked first
    EXPECT_EQ(r.exit_code, 2) << rate;
    EXPECT_NE(r.output.find("--rate"), std::string::npos) << rate << ": " << r.output;
  }
  EXPECT_EQ(test::run_d2m("no-such-command").exit_code, 2);
  EXPECT_EQ(test::run_d2m("motion-db build").exit_code, 2);  // missing inputs and -o
}

TEST(Cli, BuildAndInfoJson) {
  const auto dir = test::temp_dir("cli-db");
  for (std::uint32_t s : {1u, 2u}) {
    auto g = generate_dance_clip({.bpm = 120, .seconds = 10, .fps = 60, .seed = s});
    write_bvh_file((dir / ("clip" + std::to_string(s) + ".bvh")).string(), g.clip);
  }
  const auto lib = (dir / "lib.d2mdb").string();
  const auto b = test::run_d2m("motion-db build " + dir.string() + " -o " + lib);
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const auto r = test::run_d2m("motion-db info " + lib + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["clips"].size(), 2u);
  for (const char* key : {"name", "frames", "fps", "duration_s", "keyframes", "keyframe_rate_hz", "intensity_mean"})
    EXPECT_TRUE(j["clips"][0].contains(key)) << key;
  EXPECT_EQ(j["clips"][0]["frames"], 600);
  EXPECT_NEAR(j["clips"][0]["keyframe_rate_hz"].get<double>(), 2.0, 0.5);  // 120 bpm, one stop a beat, some half-time
  EXPECT_GT(j["transitions"].get<int>(), 0);
}

TEST(Cli, BadInputExitsTwoAndWritesNothing) {
  const auto dir = test::temp_dir("cli-bad");
  auto g = generate_dance_clip({.bpm = 120, .seconds = 2, .fps = 60, .seed = 1});
  std::string text = bvh_string(g.clip);
  test::write_text(dir / "cut.bvh", text.substr(0, text.size() - 300));
  const auto out = dir / "lib.d2mdb";
  const auto r = test::run_d2m("motion-db build " + (dir / "cut.bvh").string() + " -o " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cut.bvh:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("truncated MOTION"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));

  test::write_text(dir / "junk.d2mdb", "not a database at all, just text");
  const auto i = test::run_d2m("motion-db info " + (dir / "junk.d2mdb").string());
  EXPECT_EQ(i.exit_code, 2);
  EXPECT_NE(i.output.find("bad magic"), std::string::npos) << i.output;
  EXPECT_EQ(test::run_d2m("motion-plot " + (dir / "nothing.bvh").string() + " -o " + (dir / "x.png").string()).exit_code, 2);

  // A song that is not there and a path that is there but is no file are told apart.
  const auto missing = test::run_d2m("beats " + (dir / "no-song.wav").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("no such audio file"), std::string::npos) << missing.output;
  for (const std::string& not_file : {dir.string(), std::string("/dev/null")}) {
    const auto r2 = test::run_d2m("beats " + not_file);
    EXPECT_EQ(r2.exit_code, 2) << not_file;
    EXPECT_NE(r2.output.find("not a regular file"), std::string::npos) << r2.output;
  }
}

// A song file cut short (a copy or a download that stopped): libsndfile would play what is there, so the
// reader checks the header's promise. WAV: the data chunk's size; FLAC: the frame count.
TEST(Cli, TruncatedAudioIsAClearErrorAndWritesNothing) {
  const auto dir = test::temp_dir("cli-cut-audio");
  const std::vector<float> clicks = test::click_track(120, 8, 0.5, 44100);
  write_wav_mono((dir / "song.wav").string(), clicks, 44100);
  SF_INFO info{};
  info.samplerate = 44100, info.channels = 1, info.format = SF_FORMAT_FLAC | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open((dir / "song.flac").string().c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
  sf_writef_float(f, clicks.data(), static_cast<sf_count_t>(clicks.size()));
  sf_close(f);
  for (const char* ext : {"wav", "flac"}) {
    const auto whole = dir / (std::string("song.") + ext), cut = dir / (std::string("cut.") + ext);
    const std::string bytes = test::read_text(whole);
    test::write_text(cut, bytes.substr(0, bytes.size() / 3));
    const auto ok = test::run_d2m("dance " + whole.string() + " -o " + (dir / "whole.bvh").string());
    EXPECT_EQ(ok.exit_code, 0) << ext << ": " << ok.output;
    const auto out = dir / "cut.bvh";
    for (const std::string& cmd : {"dance " + cut.string() + " -o " + out.string(), "beats " + cut.string(),
                                  "beats --online " + cut.string(), "live --file " + cut.string() + " --freewheel --headless -q"}) {
      const auto r = test::run_d2m(cmd);
      EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.output;
      EXPECT_NE(r.output.find("truncated"), std::string::npos) << cmd << ": " << r.output;
    }
    EXPECT_FALSE(std::filesystem::exists(out)) << ext;
  }
  std::filesystem::remove_all(dir);
}

// Ten hours of audio would not fit the full-song analysis in memory: a file over its limit is refused
// from its header, before anything is read. (The file is sparse: 62 minutes of zeros, at 8 kHz.)
TEST(Cli, SongLongerThanTheAnalysisTakesIsAClearError) {
  const auto dir = test::temp_dir("cli-long-audio");
  const auto wav = dir / "long.wav";
  const std::uint32_t rate = 8000, bytes = rate * 2 * 62 * 60;
  std::string h = "RIFF";
  auto u32 = [&h](std::uint32_t v) { for (int i = 0; i < 4; ++i) h += static_cast<char>((v >> (8 * i)) & 0xff); };
  auto u16 = [&h](std::uint16_t v) { h += static_cast<char>(v & 0xff), h += static_cast<char>(v >> 8); };
  u32(36 + bytes), h += "WAVEfmt ", u32(16), u16(1), u16(1), u32(rate), u32(rate * 2), u16(2), u16(16), h += "data", u32(bytes);
  test::write_text(wav, h);
  std::filesystem::resize_file(wav, h.size() + bytes);
  const auto out = dir / "d.bvh";
  for (const std::string& cmd : {"analyze " + wav.string(), "dance " + wav.string() + " -o " + out.string()}) {
    const auto r = test::run_d2m(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.output;
    EXPECT_NE(r.output.find("62.0 min long"), std::string::npos) << cmd << ": " << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

TEST(Cli, MotionPlotWritesAPng) {
  const auto dir = test::temp_dir("cli-plot");
  auto g = generate_dance_clip({.bpm = 100, .seconds = 8, .fps = 60, .seed = 2});
  write_bvh_file((dir / "c.bvh").string(), g.clip);
  const auto r = test::run_d2m("motion-plot " + (dir / "c.bvh").string() + " -o " + (dir / "c.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string png = test::read_text(dir / "c.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

}  // namespace
}  // namespace d2m

namespace d2m {
namespace {

// stderr alone, and the exit code, of a d2m command line.
std::pair<int, std::vector<std::string>> stderr_lines(const std::string& args) {
  const auto r = test::run_shell("JACK_DEFAULT_SERVER=d2m-no-such-server " + std::string(D2M_BINARY) + " " + args + " 2>&1 >/dev/null");
  std::vector<std::string> lines;
  std::istringstream in(r.output);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return {r.exit_code, lines};
}

// ALSA's and JACK's own complaints (62 lines without a sound card) stay out of the way: at most two
// lines, each d2m's own. (Run where there is no sound card and no JACK server by that name, as in CI;
// with a sound card, `devices` just lists it.)
TEST(Cli, NoSoundCardIsOneClearLineNotLibraryChatter) {
  const auto [code, lines] = stderr_lines("devices");
  EXPECT_EQ(code, 0);
  EXPECT_LE(lines.size(), 2u);
  for (const auto& l : lines) EXPECT_EQ(l.rfind("d2m:", 0), 0u) << l;
  const auto [live_code, live_lines] = stderr_lines("live --motions builtin --device no-such-device --headless --duration 1");
  EXPECT_EQ(live_code, 2);
  ASSERT_GE(live_lines.size(), 1u);
  EXPECT_LE(live_lines.size(), 2u);
  for (const auto& l : live_lines) EXPECT_EQ(l.rfind("d2m:", 0), 0u) << l;
  // --verbose shows them, routed through d2m.
  const auto [v_code, v_lines] = stderr_lines("devices --verbose");
  EXPECT_EQ(v_code, 0);
  for (const auto& l : v_lines) EXPECT_EQ(l.rfind("d2m:", 0), 0u) << l;
}

// Before a real-time source starts, d2m live locks its memory where that is safe (root, or an unlimited
// memlock) and says so; --no-memory-lock leaves it, and a freewheeling file has no deadline to lock it for.
TEST(Cli, LiveSaysWhetherItLockedItsMemory) {
  const auto dir = test::temp_dir("memlock");
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(120, 1.0, 0.1, 44100), 44100);
  const std::string song = (dir / "clicks.wav").string();
  const auto status = [&](const std::string& extra) {
    const auto [code, lines] = stderr_lines("live --motions builtin --file " + song + " --headless" + extra);
    EXPECT_EQ(code, 0) << extra;
    for (const auto& l : lines)
      if (l.rfind("d2m live:", 0) == 0) return l;
    return std::string("(no status line)");
  };
  rlimit memlock{};
  ASSERT_EQ(getrlimit(RLIMIT_MEMLOCK, &memlock), 0);
  const bool may = geteuid() == 0 || memlock.rlim_cur == RLIM_INFINITY;
  const std::string plain = status("");
  EXPECT_NE(plain.find(may ? "; memory locked" : "memory not locked: RLIMIT_MEMLOCK is"), std::string::npos) << plain;
  const std::string off = status(" --no-memory-lock");
  EXPECT_NE(off.find("memory not locked (--no-memory-lock)"), std::string::npos) << off;
  const std::string fw = status(" --freewheel");
  EXPECT_NE(fw.find("memory not locked: freewheeling"), std::string::npos) << fw;
  std::filesystem::remove_all(dir);
}

// No beats, and why: digital silence, a level below the silence threshold (with the level, so that a
// recording that is only very quiet can be turned up), or a sound too short to follow.
TEST(Cli, BeatsSayWhyASongHasNone) {
  const auto dir = test::temp_dir("why-silent");
  std::vector<float> faint(44100 * 4);
  for (size_t i = 0; i < faint.size(); ++i) faint[i] = (i % 2 ? 1e-4f : -1e-4f);  // -80 dBFS
  write_wav_mono((dir / "zero.wav").string(), std::vector<float>(44100 * 4, 0.0f), 44100);
  write_wav_mono((dir / "faint.wav").string(), faint, 44100);
  std::vector<float> blip(2000);  // 45 ms of a loud square wave: less than a beat
  for (size_t i = 0; i < blip.size(); ++i) blip[i] = (i / 50) % 2 ? 0.3f : -0.3f;
  write_wav_mono((dir / "blip.wav").string(), blip, 44100);
  const auto said = [&](const char* name) {
    const auto r = test::run_d2m("beats " + (dir / name).string());
    EXPECT_EQ(r.exit_code, 0) << name;
    return r.output;
  };
  EXPECT_NE(said("zero.wav").find("no beats: the signal is digital silence"), std::string::npos);
  const std::string f = said("faint.wav");
  const auto at = f.find("no beats: the signal is silent (RMS ");
  ASSERT_NE(at, std::string::npos) << f;
  EXPECT_NEAR(std::stod(f.substr(at + 36)), -80, 1.5) << f;  // 16-bit samples: -80 dBFS to within a step
  EXPECT_NE(f.find("below -70 dBFS counts as silence"), std::string::npos) << f;
  EXPECT_NE(said("blip.wav").find("no beats: the signal is too short or has no onsets"), std::string::npos) << said("blip.wav");
  std::filesystem::remove_all(dir);
}

// A dancer that waits is explained: the status says when the input falls below the silence gate (with
// its level, and what to do) and when music comes back, in real time as a user would run it.
TEST(Cli, LiveSaysWhenTheInputIsTooQuietForTheDancer) {
  const auto dir = test::temp_dir("gate");
  auto song = test::click_track(120, 2.5, 0.1, 44100);
  const auto faint = test::click_track(120, 3.0, 0.1, 44100);
  for (float v : faint) song.push_back(1e-4f * v);  // the same clicks 80 dB down
  write_wav_mono((dir / "gate.wav").string(), song, 44100);
  const auto [code, lines] = stderr_lines("live --motions builtin --file " + (dir / "gate.wav").string() + " --headless --no-memory-lock");
  EXPECT_EQ(code, 0);
  int music = -1, quiet = -1;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    const std::string& l = lines[static_cast<size_t>(i)];
    if (l.find("d2m live: music at ") == 0) music = i;
    if (l.find("d2m live: the input is quiet (") == 0 && l.find("raise the input's gain") != std::string::npos) quiet = i;
  }
  ASSERT_GE(music, 0) << "no line for the music";
  ASSERT_GE(quiet, 0) << "no line for the quiet";
  EXPECT_LT(music, quiet);
  const std::string& q = lines[static_cast<size_t>(quiet)];
  const double db = std::stod(q.substr(q.find('(') + 1));
  EXPECT_LT(db, -55);
  EXPECT_GT(db, -110) << "the faint clicks' level, not silence: " << q;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace d2m

namespace d2m {
namespace {

std::vector<double> beat_times(const std::string& text) {
  std::vector<double> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && (std::isdigit(static_cast<unsigned char>(l[0])) || l[0] == '.')) out.push_back(std::stod(l));
  return out;
}

// F-measure with the usual 70 ms window, each reference beat matched at most once.
double f_measure(const std::vector<double>& ref, const std::vector<double>& est) {
  if (ref.empty() || est.empty()) return 0;
  std::vector<bool> used(ref.size(), false);
  int hits = 0;
  for (double e : est)
    for (size_t i = 0; i < ref.size(); ++i)
      if (!used[i] && std::abs(ref[i] - e) <= 0.07) {
        used[i] = true, ++hits;
        break;
      }
  return 2.0 * hits / static_cast<double>(ref.size() + est.size());
}

// --min-bpm / --max-bpm: a user who knows a song's tempo range can say so, and both trackers keep to it.
// A bare 90-bpm click track says nothing of its level (the built-in model may take it at 180); told
// 70-130 bpm, offline and live give its own beats. A range that is reversed, too narrow or out of bounds
// is refused, by every command that takes one.
TEST(Cli, ATempoRangeHoldsTheTrackersToIt) {
  const auto dir = test::temp_dir("tempo-range");
  std::vector<double> clicks;
  write_wav_mono((dir / "clicks.wav").string(), test::click_track(90, 24, 0.5, 44100, &clicks), 44100);
  const std::string song = (dir / "clicks.wav").string();
  const auto after5 = [](std::vector<double> v) {
    v.erase(v.begin(), std::lower_bound(v.begin(), v.end(), 5.0));
    return v;
  };
  // The live engine's beat events, from its event log.
  const auto live_beats = [&](const std::string& range) {
    const std::string events = (dir / "events.jsonl").string();
    std::vector<double> t;
    if (test::run_d2m("live --motions builtin --file " + song + " --freewheel --headless -q --events " + events + " " + range).exit_code != 0) return t;
    std::ifstream in(events);
    for (std::string l; std::getline(in, l);) {
      const auto j = nlohmann::json::parse(l);
      if (j["type"] == "beat") t.push_back(j["t"].get<double>());
    }
    return t;
  };
  const std::string range = "--min-bpm 70 --max-bpm 130";
  for (const std::string how : {"beats", "beats --online", "live"}) {
    std::vector<double> est;
    if (how == "live") {
      est = live_beats(range);
    } else {
      const auto r = test::run_shell(std::string(D2M_BINARY) + " " + how + " " + song + " " + range + " 2>/dev/null");
      ASSERT_EQ(r.exit_code, 0) << how;
      est = beat_times(r.output);
    }
    ASSERT_GT(est.size(), 10u) << how;
    std::vector<double> gaps;
    for (size_t i = 1; i < est.size(); ++i) gaps.push_back(est[i] - est[i - 1]);
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
    EXPECT_NEAR(60.0 / gaps[gaps.size() / 2], 90.0, 2.0) << how;
    EXPECT_GE(f_measure(after5(clicks), after5(est)), 0.95) << how;
  }
  const std::string out = (dir / "d.bvh").string();
  for (const char* bad : {"--min-bpm 130 --max-bpm 120", "--min-bpm 120 --max-bpm 125", "--max-bpm 300", "--min-bpm nan"})
    for (const std::string& cmd : {"beats " + song, "beats --online " + song, "analyze " + song, "dance " + song + " -o " + out,
                                   "live --motions builtin --file " + song + " --freewheel --headless -q"}) {
      const auto r = test::run_d2m(cmd + " " + bad);
      EXPECT_EQ(r.exit_code, 2) << cmd << " " << bad << ": " << r.output;
      EXPECT_NE(r.output.find("bpm"), std::string::npos) << cmd << " " << bad << ": " << r.output;
    }
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

// What phones and music stores give people: AAC in M4A, read through FFmpeg's libraries, with the same
// beats as the WAV it was made from, and the same refusal when it is cut short.
TEST(Cli, M4aGivesTheBeatsOfItsWavAndACutOneIsRefused) {
  ASSERT_EQ(std::system("command -v ffmpeg > /dev/null"), 0) << "ffmpeg is not installed (scripts/setup.sh installs it)";
  const auto dir = test::temp_dir("m4a");
  const std::string wav = (dir / "song.wav").string();
  ASSERT_EQ(test::run_d2m("demo-song -o " + wav).exit_code, 0);
  for (const char* flags : {"", "-movflags +faststart"}) {
    const std::string m4a = (dir / "song.m4a").string();
    ASSERT_EQ(std::system(("ffmpeg -loglevel error -y -i " + wav + " -c:a aac -b:a 128k " + flags + " " + m4a).c_str()), 0);
    const auto a = test::run_d2m("beats " + wav), b = test::run_d2m("beats " + m4a);
    ASSERT_EQ(a.exit_code, 0) << a.output;
    ASSERT_EQ(b.exit_code, 0) << b.output;
    const auto ref = beat_times(a.output), est = beat_times(b.output);
    EXPECT_GT(ref.size(), 60u);
    EXPECT_GE(f_measure(ref, est), 0.99) << flags;
    // Cut to a third: refused with exit 2 either way (with the index at the end the file no longer
    // opens; with it at the start the audio ends before the length it gives).
    const std::string bytes = test::read_text(m4a);
    test::write_text(dir / "cut.m4a", bytes.substr(0, bytes.size() / 3));
    const auto cut = test::run_d2m("beats " + (dir / "cut.m4a").string());
    EXPECT_EQ(cut.exit_code, 2) << flags << ": " << cut.output;
    EXPECT_NE(cut.output.find("cut.m4a"), std::string::npos) << cut.output;
  }
  std::filesystem::remove_all(dir);
}

// FFmpeg's hundred libraries are loaded only for a file libsndfile cannot read (rt/audio/decoded_audio.hpp):
// the dynamic loader's own log says which libraries a run opened.
TEST(Cli, FfmpegIsLoadedOnlyForTheFilesThatNeedIt) {
  ASSERT_EQ(std::system("command -v ffmpeg > /dev/null"), 0) << "ffmpeg is not installed (scripts/setup.sh installs it)";
  const auto dir = test::temp_dir("lazy-ffmpeg");
  const std::string wav = (dir / "song.wav").string(), m4a = (dir / "song.m4a").string();
  ASSERT_EQ(test::run_d2m("demo-song -o " + wav).exit_code, 0);
  ASSERT_EQ(std::system(("ffmpeg -loglevel error -y -i " + wav + " -c:a aac " + m4a).c_str()), 0);
  const auto opened = [](const std::string& song) {
    return test::run_shell("LD_DEBUG=files " + std::string(D2M_BINARY) + " beats " + song + " 2>&1 >/dev/null").output;
  };
  const std::string a = opened(wav), b = opened(m4a);
  EXPECT_EQ(a.find("libavformat"), std::string::npos) << "a WAV loaded FFmpeg";
  EXPECT_NE(a.find("libsndfile"), std::string::npos) << a.substr(0, 2000);
  EXPECT_NE(b.find("d2m_ffmpeg.so"), std::string::npos) << b.substr(0, 2000);
  EXPECT_NE(b.find("libavformat"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// The stage commands live in d2m-stage (cli/stage_commands.hpp): an offline command loads none of
// their libraries, a stage command gets them and its own help and exit codes through d2m, and a d2m
// without d2m-stage beside it says so.
TEST(Cli, StageLibrariesAreLoadedOnlyByTheStageCommands) {
  const auto dir = test::temp_dir("stage-split");
  const std::string wav = (dir / "song.wav").string();
  ASSERT_EQ(test::run_d2m("demo-song -o " + wav).exit_code, 0);
  const auto opened = [](const std::string& args) { return test::run_shell("LD_DEBUG=files " + std::string(D2M_BINARY) + " " + args + " 2>&1"); };
  const auto offline = opened("beats " + wav);
  EXPECT_EQ(offline.exit_code, 0);
  EXPECT_NE(offline.output.find("libsndfile"), std::string::npos) << offline.output.substr(0, 2000);
  for (const char* lib : {"libjack", "libportaudio", "libasound", "libglfw", "libOpenGL", "libX11", "liblo", "libssl"})
    EXPECT_EQ(offline.output.find(lib), std::string::npos) << "d2m beats loaded " << lib;
  const auto live = opened("live --help");
  EXPECT_EQ(live.exit_code, 0);
  EXPECT_NE(live.output.find("libjack"), std::string::npos);
  EXPECT_NE(live.output.find("--jack"), std::string::npos) << "not live's own help";
  const auto bad = test::run_d2m("view --bvh x.bvh --no-such-option");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("no-such-option"), std::string::npos) << bad.output;
  const std::string alone = (dir / "d2m").string();
  std::filesystem::copy_file(D2M_BINARY, alone);
  const auto lost = test::run_shell(alone + " live --help 2>&1");
  EXPECT_EQ(lost.exit_code, 1);
  EXPECT_NE(lost.output.find("d2m-stage"), std::string::npos) << lost.output;
  EXPECT_EQ(test::run_shell(alone + " beats " + wav + " > /dev/null").exit_code, 0) << "the offline commands need no d2m-stage";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace d2m
