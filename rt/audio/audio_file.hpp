#pragma once
// Audio files in (WAV, FLAC, OGG, AIFF, MP3 and whatever else libsndfile reads; AAC / M4A and the rest
// through FFmpeg's libraries), any rate and channel count,
// mixed to mono and resampled with libsamplerate to the analysis rate, block by block so that a file of
// any length is read in bounded memory.
#include <cstddef>
#include <string>
#include <vector>

typedef struct sf_private_tag SNDFILE;
typedef struct SRC_STATE_tag SRC_STATE;

#include <memory>

namespace d2m {

class DecodedAudio;

// The sample rates and channel counts the reader accepts.
constexpr int kMinAudioRate = 8000, kMaxAudioRate = 192000, kMaxAudioChannels = 64;

class AudioFileReader {
 public:
  // Throws InputError for a missing, empty, non-audio or truncated-header file.
  AudioFileReader(const std::string& path, double target_rate);
  ~AudioFileReader();
  AudioFileReader(const AudioFileReader&) = delete;
  AudioFileReader& operator=(const AudioFileReader&) = delete;

  double source_rate() const { return source_rate_; }
  int source_channels() const { return channels_; }
  double duration_s() const { return frames_ / source_rate_; }
  // Reads up to `max` mono samples at the target rate; returns 0 at the end. NaN and infinite samples
  // are an InputError (a float WAV can hold them).
  size_t read(float* out, size_t max);

 private:
  size_t read_source(float* interleaved, size_t frames);

  std::string path_;
  SNDFILE* file_ = nullptr;
  std::unique_ptr<DecodedAudio> ffmpeg_;  // when libsndfile cannot read the file
  SRC_STATE* src_ = nullptr;
  double source_rate_ = 0, target_rate_ = 0;
  int channels_ = 0;
  long long frames_ = 0;       // as the header says
  long long read_frames_ = 0;  // source frames read so far
  bool eof_ = false;
  std::vector<float> interleaved_, mono_;
  size_t mono_pos_ = 0, mono_len_ = 0;
};

// File extensions of the formats read ("wav", "flac", "ogg", "mp3", ... from libsndfile; "m4a", "aac"
// ... through FFmpeg).
std::vector<std::string> readable_audio_formats();

// The whole file at `rate`, for tests and short clips.
std::vector<float> read_audio_mono(const std::string& path, double rate);

// Writes mono float samples as a 16-bit WAV, atomically.
void write_wav_mono(const std::string& path, const std::vector<float>& samples, int rate);

}  // namespace d2m
