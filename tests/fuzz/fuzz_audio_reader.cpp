// libFuzzer target: any bytes opened as an audio file give samples (finite, at the asked rate) or an
// InputError, nothing else. The bytes go through a file, since libsndfile and FFmpeg open paths.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "rt/audio/audio_file.hpp"
#include "rt/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/dev/shm/d2m-fuzz-audio-" + std::to_string(getpid());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    d2m::AudioFileReader reader(path, 22050.0);
    std::vector<float> block(4096);
    size_t total = 0;
    // A header may promise hours of audio the bytes cannot hold; a million samples is enough to read through.
    for (size_t n; total < (1u << 20) && (n = reader.read(block.data(), block.size())) > 0; total += n)
      for (size_t i = 0; i < n; ++i)
        if (!std::isfinite(block[i])) std::abort();  // the reader promises finite samples or an error
  } catch (const d2m::InputError&) {
  }
  return 0;
}
