#pragma once
// A decoder for audio libsndfile cannot read (AAC / M4A, the audio of video files), through FFmpeg's
// libraries. FFmpeg pulls in about a hundred shared libraries, which take some 45 ms to load: so its
// decoder is a module (d2m_ffmpeg.so, beside the d2m executable) loaded the first time such a file is
// opened, and commands that never meet one never load it.
#include <cstddef>
#include <memory>
#include <string>

namespace d2m {

class DecodedAudio {
 public:
  virtual ~DecodedAudio() = default;
  virtual int sample_rate() const = 0;
  virtual int channels() const = 0;
  virtual long long frames() const = 0;  // as the container says (0 when it does not)
  // Up to `max_frames` interleaved frames; 0 at the end. A decoding error is an InputError.
  virtual size_t read(float* interleaved, size_t max_frames) = 0;
};

// Opens `path` with FFmpeg. Throws NotAudioError when FFmpeg cannot open it or it has no audio stream;
// returns null, and says why in *unavailable, when the decoder module cannot be loaded.
std::unique_ptr<DecodedAudio> open_with_ffmpeg(const std::string& path, std::string* unavailable);

}  // namespace d2m

// The module's one entry point (rt/audio/ffmpeg_module.cpp): a decoder the caller owns.
extern "C" d2m::DecodedAudio* d2m_ffmpeg_open(const std::string& path);
