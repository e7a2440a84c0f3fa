// open_with_ffmpeg() for a program that links FFmpeg's decoder in (the audio fuzzer) instead of loading
// its module: the same decoder, no dlopen.
#include "ffmpeg_decoder.hpp"

namespace d2m {

std::unique_ptr<DecodedAudio> open_with_ffmpeg(const std::string& path, std::string*) { return std::make_unique<FfmpegDecoder>(path); }

}  // namespace d2m
