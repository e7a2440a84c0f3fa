// The FFmpeg decoder module's entry point (built as d2m_ffmpeg.so; rt/audio/decoded_audio.hpp says why).
#include "ffmpeg_decoder.hpp"

extern "C" d2m::DecodedAudio* d2m_ffmpeg_open(const std::string& path) { return new d2m::FfmpegDecoder(path); }
