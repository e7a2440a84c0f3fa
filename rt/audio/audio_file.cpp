#include "audio_file.hpp"

#include <samplerate.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "decoded_audio.hpp"
#include "rt/core/atomic_file.hpp"
#include "rt/core/error.hpp"

namespace d2m {

namespace {
constexpr size_t kBlock = 4096;  // source frames per read

// A WAV whose data chunk promises more bytes than the file holds (a copy or a download cut short):
// libsndfile plays what is there and only notes "data : N (should be M)" in its log. Streaming writers
// that could not seek back leave 0 or all ones as the size: those are not truncation.
std::string truncation(SNDFILE* f) {
  char log[8192] = {};
  sf_command(f, SFC_GET_LOG_INFO, log, sizeof log);
  for (const char* p = log; (p = std::strstr(p, "data : ")) != nullptr; ++p) {
    if (p != log && p[-1] != '\n') continue;
    unsigned long long said = 0, is = 0;
    if (std::sscanf(p, "data : %llu (should be %llu)", &said, &is) != 2) continue;
    if (said == 0 || said >= 0x7fffffffULL) continue;
    if (said > is + 64)
      return "its header promises " + std::to_string(said) + " bytes of audio, the file holds " + std::to_string(is);
  }
  return {};
}

// A RIFF WAVE file's chunks before its audio must fit in the file: libsndfile walks a chunk that claims
// more bytes than follow, and for a 205-byte file whose LIST chunk claims 4 GB it did not return for
// minutes (found by the audio fuzzer). The data chunk itself may be cut short; truncation() judges that.
std::string oversized_chunk(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[12];
  if (!in.read(reinterpret_cast<char*>(head), 12) || std::memcmp(head, "RIFF", 4) != 0 || std::memcmp(head + 8, "WAVE", 4) != 0) return {};
  const auto id_at = [&](std::uintmax_t pos, unsigned char* c) {
    if (pos + 8 > file_size || !in.seekg(static_cast<std::streamoff>(pos)) || !in.read(reinterpret_cast<char*>(c), 8)) return false;
    for (int i = 0; i < 4; ++i)
      if (c[i] < 32 || c[i] > 126) return false;  // not a chunk id: the structure is lost, libsndfile judges
    return true;
  };
  std::uintmax_t at = 12;
  unsigned char chunk[8];
  while (id_at(at, chunk)) {
    const std::uintmax_t size = chunk[4] | (chunk[5] << 8) | (chunk[6] << 16) | (static_cast<std::uintmax_t>(chunk[7]) << 24);
    const std::string id(reinterpret_cast<const char*>(chunk), 4);
    if (id == "data") return {};
    if (at + 8 + size > file_size)
      return "its '" + id + "' chunk claims " + std::to_string(size) + " bytes, the file has " + std::to_string(file_size - at - 8) + " after it";
    // libsndfile walks a LIST chunk's entries too: an 83-byte file whose INFO entry claimed 4 GB inside a
    // 26-byte LIST held sf_open for over ten minutes (the audio fuzzer again). Each entry must fit in its LIST.
    if (id == "LIST" && size >= 4) {
      const std::uintmax_t list_end = at + 8 + size;
      unsigned char entry[8];
      for (std::uintmax_t e = at + 12; e + 8 <= list_end && id_at(e, entry);) {
        const std::uintmax_t entry_size = entry[4] | (entry[5] << 8) | (entry[6] << 16) | (static_cast<std::uintmax_t>(entry[7]) << 24);
        if (e + 8 + entry_size > list_end)
          return "its LIST chunk's '" + std::string(reinterpret_cast<const char*>(entry), 4) + "' entry claims " + std::to_string(entry_size) +
                 " bytes, the LIST has " + std::to_string(list_end - e - 8) + " after it";
        const std::uintmax_t end = e + 8 + entry_size;
        unsigned char next[8];
        e = end + ((entry_size & 1) && (id_at(end + 1, next) || !id_at(end, next)) ? 1 : 0);
      }
      in.clear();
    }
    // An odd-sized chunk is padded to even, but some writers leave the pad out: follow whichever is a chunk.
    const std::uintmax_t end = at + 8 + size;
    unsigned char next[8];
    const bool padded = (size & 1) && (id_at(end + 1, next) || !id_at(end, next));
    at = end + (padded ? 1 : 0);
    in.clear();
  }
  return {};
}
}  // namespace

AudioFileReader::AudioFileReader(const std::string& path, double target_rate) : path_(path), target_rate_(target_rate) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    // A directory or a device exists, and "no such file" would send the user looking for a typo.
    if (std::filesystem::exists(path, ec)) throw InputError(path + ": not a regular file, so not an audio file");
    throw InputError(path + ": no such audio file");
  }
  if (std::filesystem::file_size(path, ec) == 0) throw NotAudioError(path + ": empty file, not audio");
  if (const std::string why = oversized_chunk(path, std::filesystem::file_size(path, ec)); !why.empty())
    throw InputError(path + ": damaged WAV: " + why);
  SF_INFO info{};
  file_ = sf_open(path.c_str(), SFM_READ, &info);
  if (!file_) {
    // Not one of libsndfile's formats: FFmpeg's libraries read AAC / M4A and the audio of most containers.
    std::string sndfile_says = sf_strerror(nullptr);
    if (!sndfile_says.empty() && sndfile_says.back() == '.') sndfile_says.pop_back();
    std::string unavailable;
    try {
      ffmpeg_ = open_with_ffmpeg(path, &unavailable);
    } catch (const NotAudioError&) {
      throw NotAudioError(path + ": not a readable audio file (" + sndfile_says + ")");
    }
    if (!ffmpeg_)
      throw NotAudioError(path + ": not a readable audio file (" + sndfile_says + "; FFmpeg's decoder, for the other formats, could not be loaded: " +
                          unavailable + ")");
    info.samplerate = ffmpeg_->sample_rate();
    info.channels = ffmpeg_->channels();
    info.frames = ffmpeg_->frames();  // 0 (a stream without a length) is refused below
  }
  source_rate_ = info.samplerate;
  channels_ = info.channels;
  frames_ = info.frames;
  const auto close_source = [this] {
    if (file_) sf_close(file_), file_ = nullptr;
    ffmpeg_.reset();
  };
  if (source_rate_ < kMinAudioRate || source_rate_ > kMaxAudioRate) {
    close_source();
    throw InputError(path + ": sample rate " + std::to_string(info.samplerate) + " Hz is outside 8 kHz to 192 kHz");
  }
  if (channels_ < 1 || channels_ > kMaxAudioChannels) {
    close_source();
    throw InputError(path + ": implausible channel count " + std::to_string(channels_));
  }
  if (frames_ <= 0) {
    close_source();
    throw InputError(path + ": no audio frames (zero length or truncated)");
  }
  if (const std::string t = file_ ? truncation(file_) : std::string(); !t.empty()) {
    close_source();
    throw InputError(path + ": truncated: " + t);
  }
  int err = 0;
  src_ = src_new(SRC_SINC_FASTEST, 1, &err);
  if (!src_) {
    close_source();
    throw std::runtime_error(std::string("libsamplerate: ") + src_strerror(err));
  }
  interleaved_.resize(kBlock * static_cast<size_t>(channels_));
  mono_.resize(kBlock);
}

AudioFileReader::~AudioFileReader() {
  if (src_) src_delete(src_);
  if (file_) sf_close(file_);
}

size_t AudioFileReader::read_source(float* interleaved, size_t frames) {
  if (ffmpeg_) return ffmpeg_->read(interleaved, frames);
  const sf_count_t got = sf_readf_float(file_, interleaved, static_cast<sf_count_t>(frames));
  return got > 0 ? static_cast<size_t>(got) : 0;
}

size_t AudioFileReader::read(float* out, size_t max) {
  size_t written = 0;
  const double ratio = target_rate_ / source_rate_;
  while (written < max) {
    if (mono_pos_ == mono_len_ && !eof_) {
      const auto got = static_cast<long long>(read_source(interleaved_.data(), kBlock));
      if (got <= 0) {
        eof_ = true;
        // A compressed file cut short (FLAC, Ogg) decodes up to the cut and then ends early: its header
        // said how many frames there would be. (Small differences are encoders' padding, not truncation.)
        if (read_frames_ + std::max<long long>(static_cast<long long>(kBlock), frames_ / 100) < frames_)
          throw InputError(path_ + ": truncated: the header promises " + std::to_string(frames_) + " frames, the audio ends after " +
                           std::to_string(read_frames_));
      }
      read_frames_ += std::max<long long>(got, 0);
      mono_len_ = static_cast<size_t>(std::max<long long>(got, 0));
      mono_pos_ = 0;
      for (size_t i = 0; i < mono_len_; ++i) {
        float s = 0.0f;
        for (int c = 0; c < channels_; ++c) s += interleaved_[i * static_cast<size_t>(channels_) + static_cast<size_t>(c)];
        if (!std::isfinite(s)) throw InputError(path_ + ": NaN or infinite sample values");
        mono_[i] = s / static_cast<float>(channels_);
      }
    }
    if (std::abs(ratio - 1.0) < 1e-12) {  // the file is at the target rate: no resampler in the way
      const size_t n = std::min(mono_len_ - mono_pos_, max - written);
      std::copy(mono_.begin() + static_cast<long>(mono_pos_), mono_.begin() + static_cast<long>(mono_pos_ + n), out + written);
      mono_pos_ += n;
      written += n;
      if (eof_ && mono_pos_ == mono_len_) break;
      continue;
    }
    SRC_DATA d{};
    d.data_in = mono_.data() + mono_pos_;
    d.input_frames = static_cast<long>(mono_len_ - mono_pos_);
    d.data_out = out + written;
    d.output_frames = static_cast<long>(max - written);
    d.src_ratio = ratio;
    d.end_of_input = eof_ ? 1 : 0;
    if (const int e = src_process(src_, &d)) throw std::runtime_error(std::string("libsamplerate: ") + src_strerror(e));
    mono_pos_ += static_cast<size_t>(d.input_frames_used);
    written += static_cast<size_t>(d.output_frames_gen);
    if (eof_ && d.output_frames_gen == 0 && mono_pos_ == mono_len_) break;
  }
  return written;
}

std::vector<std::string> readable_audio_formats() {
  std::vector<std::string> out;
  int count = 0;
  sf_command(nullptr, SFC_GET_FORMAT_MAJOR_COUNT, &count, sizeof count);
  for (int i = 0; i < count; ++i) {
    SF_FORMAT_INFO info{};
    info.format = i;
    if (sf_command(nullptr, SFC_GET_FORMAT_MAJOR, &info, sizeof info) != 0 || !info.extension) continue;
    std::string ext = info.extension;
    if (ext == "m1a") ext = "mp3";  // libsndfile names MPEG audio by its rarest extension
    if (std::find(out.begin(), out.end(), ext) == out.end()) out.push_back(ext);
  }
  for (const char* ext : {"m4a", "aac", "mp4", "opus", "wma", "webm", "mkv"})  // through FFmpeg
    if (std::find(out.begin(), out.end(), ext) == out.end()) out.push_back(ext);
  return out;
}

std::vector<float> read_audio_mono(const std::string& path, double rate) {
  AudioFileReader r(path, rate);
  std::vector<float> all;
  std::vector<float> buf(8192);
  while (size_t n = r.read(buf.data(), buf.size())) all.insert(all.end(), buf.begin(), buf.begin() + static_cast<long>(n));
  return all;
}

void write_wav_mono(const std::string& path, const std::vector<float>& samples, int rate) {
  write_path_atomically(path, [&](const std::string& tmp) {
    SF_INFO info{};
    info.samplerate = rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE* f = sf_open(tmp.c_str(), SFM_WRITE, &info);
    if (!f) throw InputError("cannot write " + path + ": " + sf_strerror(nullptr));
    const sf_count_t n = sf_writef_float(f, samples.data(), static_cast<sf_count_t>(samples.size()));
    sf_close(f);
    if (n != static_cast<sf_count_t>(samples.size())) throw InputError("writing " + path + " failed (disk full?)");
  });
}

}  // namespace d2m
