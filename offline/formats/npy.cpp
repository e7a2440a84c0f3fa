#include "npy.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

#include "rt/core/atomic_file.hpp"
#include "rt/core/error.hpp"

namespace d2m {

void write_npy(const std::string& path, const float* data, long rows, long cols) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(rows) + ", " + std::to_string(cols) + "), }";
  // Magic (6) + version (2) + length (2) + header, padded with spaces to a multiple of 64, ending in \n.
  const size_t total = (10 + header.size() + 1 + 63) / 64 * 64;
  header.append(total - 10 - header.size() - 1, ' ');
  header.push_back('\n');
  write_file_atomically(path, [&](std::ostream& o) {
    o.write("\x93NUMPY\x01\x00", 8);
    const auto n = static_cast<std::uint16_t>(header.size());
    const char len[2] = {static_cast<char>(n & 0xff), static_cast<char>(n >> 8)};
    o.write(len, 2);
    o.write(header.data(), static_cast<std::streamsize>(header.size()));
    o.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(sizeof(float) * static_cast<size_t>(rows) * static_cast<size_t>(cols)));
  });
}

NpyMatrix read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  const std::string bytes = s.str();
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0 || bytes[6] != 1) throw InputError(path + ": not a version 1 .npy file");
  const size_t hlen = static_cast<unsigned char>(bytes[8]) | static_cast<size_t>(static_cast<unsigned char>(bytes[9])) << 8;
  if (10 + hlen > bytes.size()) throw InputError(path + ": its header runs past the end of the file");
  const std::string header = bytes.substr(10, hlen);
  std::smatch m;
  if (header.find("'descr': '<f4'") == std::string::npos || header.find("'fortran_order': False") == std::string::npos ||
      !std::regex_search(header, m, std::regex(R"('shape': \((\d{1,12}), (\d{1,12})\))")))
    throw InputError(path + ": not a 2-D little-endian float32 array in C order");
  NpyMatrix out;
  out.rows = std::stol(m[1]);
  out.cols = std::stol(m[2]);
  const size_t have = bytes.size() - 10 - hlen;
  // The shape is held to the bytes present before anything is allocated for it.
  if (out.cols == 0 || static_cast<size_t>(out.rows) > have / sizeof(float) / static_cast<size_t>(out.cols) ||
      static_cast<size_t>(out.rows) * static_cast<size_t>(out.cols) * sizeof(float) != have)
    throw InputError(path + ": its shape (" + m[1].str() + ", " + m[2].str() + ") does not match the " + std::to_string(have) + " bytes of data");
  out.data.resize(static_cast<size_t>(out.rows) * static_cast<size_t>(out.cols));
  std::memcpy(out.data.data(), bytes.data() + 10 + hlen, have);
  return out;
}

}  // namespace d2m
