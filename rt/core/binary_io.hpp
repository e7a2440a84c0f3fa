#pragma once
// Little-endian byte writer and bounds-checked reader for d2m's binary files. The reader never
// reads past its buffer: a short or corrupt file becomes an InputError, not a crash.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "error.hpp"

namespace d2m {

class ByteWriter {
 public:
  template <class T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  void put_string(std::string_view s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    buf_.append(s.data(), s.size());
  }
  template <class V>
  void put_vector(const V& v) {
    using T = typename V::value_type;
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  const std::string& bytes() const { return buf_; }
  std::string& bytes() { return buf_; }

 private:
  std::string buf_;
};

class ByteReader {
 public:
  ByteReader(std::string_view data, std::string what) : data_(data), what_(std::move(what)) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string get_string(std::uint32_t max_len = 1u << 20) {
    const auto n = get<std::uint32_t>();
    if (n > max_len) fail("string length " + std::to_string(n) + " is implausible");
    need(n);
    std::string s(data_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  template <class T, class V = std::vector<T>>
  V get_vector(std::uint64_t expected_max) {
    const auto n = get<std::uint64_t>();
    if (n > expected_max) fail("array of " + std::to_string(n) + " elements where at most " + std::to_string(expected_max) + " fit");
    need(n * sizeof(T));
    V v(n);
    if (n) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  size_t remaining() const { return data_.size() - pos_; }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(what_ + ": " + msg); }

 private:
  void need(size_t n) const {
    if (n > remaining()) fail("truncated (needs " + std::to_string(n) + " more bytes at offset " + std::to_string(pos_) + ")");
  }
  std::string_view data_;
  std::string what_;
  size_t pos_ = 0;
};

}  // namespace d2m
