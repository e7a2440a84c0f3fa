// Renders one tracker module (MOD/XM/IT/S3M/...) with libopenmpt and logs the exact sample at which every
// row starts, for the beat-tracking training corpus (scripts/corpus/make_module_corpus.py builds and runs it).
//
// Why one frame per read: libopenmpt has no time-at-position call, and the time that
// set_position_order_row() reports drifts from the rendered audio (whole samples per tick, pattern loops
// counted once). Comparing order/pattern/row after every single frame gives the row starts in the samples
// that were actually rendered.
//
// Usage: render_module IN OUT.flac OUT.rows [--subsong N] [--max-seconds S]
//        render_module --probe IN        (exit 0 if libopenmpt can play IN)
// Prints "key<TAB>value" facts about the module on stdout. Bad input: message on stderr, exit 2, no output.
#include <libopenmpt/libopenmpt.hpp>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

namespace {

constexpr int kRate = 44100;
// Peak level of the written audio: modules are mixed at arbitrary levels and some clip in float.
constexpr float kPeak = 0.891f;  // -1 dBFS

struct RowStart {
  long long sample;
  int order, pattern, row, speed, tempo;
};

int fail(const std::string& msg) {
  std::cerr << "render_module: " << msg << "\n";
  return 2;
}

std::vector<char> read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {};
  return std::vector<char>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// Impulse Tracker keeps the editor's row highlight in its header: 0x1E rows per beat, 0x1F rows per measure
// (OpenMPT writes the same into its MPTM files, which share the IMPM header).
void print_it_highlight(const std::vector<char>& data) {
  if (data.size() < 0x20 || std::string(data.data(), 4) != "IMPM") return;
  const int rpb = static_cast<unsigned char>(data[0x1E]);
  const int rpm = static_cast<unsigned char>(data[0x1F]);
  std::cout << "it_rows_per_beat\t" << rpb << "\n" << "it_rows_per_measure\t" << rpm << "\n";
}

bool write_flac_atomic(const std::string& path, const std::vector<float>& audio) {
  const std::string tmp = path + ".part";
  SF_INFO info{};
  info.samplerate = kRate;
  info.channels = 1;
  info.format = SF_FORMAT_FLAC | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(tmp.c_str(), SFM_WRITE, &info);
  if (!f) return false;
  sf_command(f, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  const sf_count_t n = static_cast<sf_count_t>(audio.size());
  const bool ok = sf_writef_float(f, audio.data(), n) == n;
  sf_close(f);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

bool write_rows_atomic(const std::string& path, const std::vector<RowStart>& rows) {
  const std::string tmp = path + ".part";
  {
    std::ofstream f(tmp);
    if (!f) return false;
    f << "# sample\torder\tpattern\trow\tspeed\ttempo\n";
    for (const RowStart& r : rows)
      f << r.sample << '\t' << r.order << '\t' << r.pattern << '\t' << r.row << '\t' << r.speed << '\t' << r.tempo
        << '\n';
    if (!f) return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--probe") {
    const std::vector<char> data = read_all(argv[2]);
    if (data.empty()) return fail(std::string("cannot read ") + argv[2]);
    try {
      openmpt::module mod(data);
      std::cout << "type\t" << mod.get_metadata("type") << "\n"
                << "num_subsongs\t" << mod.get_num_subsongs() << "\n";
      return 0;
    } catch (const std::exception& e) {
      return fail(std::string("not a module: ") + e.what());
    }
  }
  if (argc < 4) {
    std::cerr << "usage: render_module IN OUT.flac OUT.rows [--subsong N] [--max-seconds S]\n"
                 "       render_module --probe IN\n";
    return 2;
  }
  const std::string in = argv[1], out_audio = argv[2], out_rows = argv[3];
  int subsong = 0;
  double max_seconds = 360.0;
  for (int i = 4; i + 1 < argc; i += 2) {
    const std::string opt = argv[i];
    if (opt == "--subsong") subsong = std::atoi(argv[i + 1]);
    else if (opt == "--max-seconds") max_seconds = std::atof(argv[i + 1]);
    else return fail("unknown option " + opt);
  }

  const std::vector<char> data = read_all(in);
  if (data.empty()) return fail("cannot read " + in);
  try {
    openmpt::module mod(data);
    if (subsong < 0 || subsong >= mod.get_num_subsongs()) return fail("no subsong " + std::to_string(subsong));
    mod.select_subsong(subsong);
    mod.set_repeat_count(0);

    std::cout << "type\t" << mod.get_metadata("type") << "\n"
              << "type_long\t" << mod.get_metadata("type_long") << "\n"
              << "tracker\t" << mod.get_metadata("tracker") << "\n"
              << "title\t" << mod.get_metadata("title") << "\n"
              << "num_subsongs\t" << mod.get_num_subsongs() << "\n"
              << "subsong\t" << subsong << "\n";
    print_it_highlight(data);

    const long long max_frames = static_cast<long long>(max_seconds * kRate);
    std::vector<float> audio;
    audio.reserve(static_cast<std::size_t>(std::min<long long>(max_frames, 120LL * kRate)));
    std::vector<RowStart> rows;
    int last_order = -1, last_pattern = -1, last_row = -1;
    bool capped = false;
    float frame = 0.0f;
    for (;;) {
      if (static_cast<long long>(audio.size()) >= max_frames) {
        capped = true;
        break;
      }
      if (mod.read(kRate, 1, &frame) == 0) break;  // end of song (repeat count 0)
      const long long start = static_cast<long long>(audio.size());
      audio.push_back(frame);
      const int order = mod.get_current_order(), pattern = mod.get_current_pattern(), row = mod.get_current_row();
      if (order != last_order || pattern != last_pattern || row != last_row) {
        // The row that changed was processed for this frame, so it starts at this frame's index.
        rows.push_back({start, order, pattern, row, mod.get_current_speed(), mod.get_current_tempo()});
        last_order = order;
        last_pattern = pattern;
        last_row = row;
      }
    }
    // At the song's end libopenmpt jumps back to its start before reporting the end: that last logged row is
    // not played.
    if (!capped && !rows.empty()) rows.pop_back();
    if (audio.empty() || rows.empty()) return fail("module renders no audio: " + in);

    float peak = 0.0f;
    for (float v : audio) peak = std::max(peak, std::fabs(v));
    const float gain = peak > 0.0f ? kPeak / peak : 1.0f;
    for (float& v : audio) v *= gain;

    // Pattern lengths of the patterns that were played, for the bar rule.
    std::vector<int> seen;
    for (const RowStart& r : rows)
      if (std::find(seen.begin(), seen.end(), r.pattern) == seen.end()) seen.push_back(r.pattern);
    std::cout << "pattern_rows\t";
    for (std::size_t i = 0; i < seen.size(); ++i)
      std::cout << (i ? "," : "") << seen[i] << ":" << mod.get_pattern_num_rows(seen[i]);
    std::cout << "\n";

    if (!write_rows_atomic(out_rows, rows)) return fail("cannot write " + out_rows);
    if (!write_flac_atomic(out_audio, audio)) {
      std::remove(out_rows.c_str());
      return fail("cannot write " + out_audio);
    }
    std::cout << "frames\t" << audio.size() << "\n"
              << "capped\t" << (capped ? 1 : 0) << "\n"
              << "peak_before_gain\t" << peak << "\n"
              << "gain\t" << gain << "\n"
              << "rows_logged\t" << rows.size() << "\n";
    return 0;
  } catch (const std::exception& e) {
    return fail("libopenmpt: " + std::string(e.what()));
  }
}
