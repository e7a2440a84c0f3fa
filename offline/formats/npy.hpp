#pragma once
// 2-D float32 arrays in NumPy's .npy format (version 1.0, little-endian, C order): how the beat network's
// training script (scripts/beat_network/) and d2m exchange spectrograms and activations.
#include <string>
#include <vector>

namespace d2m {

struct NpyMatrix {
  long rows = 0, cols = 0;
  std::vector<float> data;  // rows x cols
};

// Written to a temporary file and renamed.
void write_npy(const std::string& path, const float* data, long rows, long cols);
// Throws InputError for anything but a 2-D little-endian float32 C-order array whose header's shape
// the bytes that follow can hold.
NpyMatrix read_npy(const std::string& path);

}  // namespace d2m
