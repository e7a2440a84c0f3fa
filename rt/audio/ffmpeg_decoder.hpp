#pragma once
// Audio libsndfile cannot read — AAC / M4A from phones and music stores, the audio of a video file —
// decoded with FFmpeg's libraries (libavformat, libavcodec, libswresample), block by block, to
// interleaved float at the stream's own rate and channel count.
#include <cstddef>
#include <string>

#include "decoded_audio.hpp"

struct AVFormatContext;
struct AVCodecContext;
struct AVPacket;
struct AVFrame;
struct SwrContext;

namespace d2m {

class FfmpegDecoder final : public DecodedAudio {
 public:
  // Throws NotAudioError when FFmpeg cannot open the file or it has no audio stream.
  explicit FfmpegDecoder(const std::string& path);
  ~FfmpegDecoder() override;
  FfmpegDecoder(const FfmpegDecoder&) = delete;
  FfmpegDecoder& operator=(const FfmpegDecoder&) = delete;

  int sample_rate() const override { return rate_; }
  int channels() const override { return channels_; }
  long long frames() const override { return frames_; }
  std::string format() const { return format_; }
  size_t read(float* interleaved, size_t max_frames) override;

 private:
  bool decode_more();  // false at the end of the stream
  void release();

  std::string path_, format_;
  AVFormatContext* fmt_ = nullptr;
  AVCodecContext* codec_ = nullptr;
  AVPacket* packet_ = nullptr;
  AVFrame* frame_ = nullptr;
  SwrContext* swr_ = nullptr;
  int stream_ = -1, rate_ = 0, channels_ = 0;
  int in_format_ = -1;  // the sample format the converter was set up for
  long long frames_ = 0;
  bool flushing_ = false, done_ = false;
  float* pending_ = nullptr;       // converted samples not handed out yet
  size_t pending_frames_ = 0, pending_at_ = 0, pending_cap_ = 0;
};

}  // namespace d2m
