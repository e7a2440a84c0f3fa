#include "osc_input.hpp"

#include <arpa/inet.h>
#include <lo/lo.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "rt/core/error.hpp"
#include "rt/core/raw_clock.hpp"
#include "tap_source.hpp"

namespace d2m {

OscInput::OscInput(const std::string& where, const std::string& prefix, TapSource& tap, BeatControl& control, bool verbose)
    : prefix_(prefix), tap_(tap), control_(control), verbose_(verbose) {
  const auto colon = where.rfind(':');
  const std::string host = colon == std::string::npos ? "" : where.substr(0, colon);
  const std::string port = colon == std::string::npos ? where : where.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535)
    throw InputError("--osc-in \"" + where + "\": want [HOST:]PORT, PORT a number up to 65535");
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &res) != 0 || !res)
    throw InputError("--osc-in \"" + where + "\": cannot resolve " + (host.empty() ? "the port" : host));
  fd_ = ::socket(res->ai_family, res->ai_socktype, 0);
  const int bound = fd_ >= 0 ? ::bind(fd_, res->ai_addr, res->ai_addrlen) : -1;
  freeaddrinfo(res);
  if (bound != 0) {
    const std::string why = std::strerror(errno);
    if (fd_ >= 0) ::close(fd_);
    throw InputError("--osc-in \"" + where + "\": cannot listen there (" + why + ")");
  }
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0) port_ = ntohs(a.sin_port);
}

OscInput::~OscInput() {
  stop();
  if (fd_ >= 0) ::close(fd_);
}

void OscInput::start() {
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void OscInput::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
}

void OscInput::ignore(const std::string& why) {
  ignored_.fetch_add(1);
  const std::int64_t now = raw_clock_us();
  if (now - last_said_us_ < 1000000) {
    ++unsaid_;
    return;
  }
  if (verbose_) {
    if (unsaid_) std::fprintf(stderr, "d2m live: OSC in: ignored %s (and %llu more since the last such line)\n", why.c_str(), static_cast<unsigned long long>(unsaid_));
    else std::fprintf(stderr, "d2m live: OSC in: ignored %s\n", why.c_str());
  }
  last_said_us_ = now, unsaid_ = 0;
}

void OscInput::run() {
  char buf[65536];
  while (running_.load(std::memory_order_relaxed)) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    const std::int64_t at = raw_clock_us();  // a tap's time: when it arrived
    if (n > 0) packet(buf, static_cast<std::size_t>(n), at, 0);
  }
}

void OscInput::packet(const char* d, std::size_t size, std::int64_t at, int depth) {
  if (size >= 16 && std::memcmp(d, "#bundle", 8) == 0) {
    if (depth > 4) return ignore("a bundle nested too deep");
    // "#bundle", a time tag, then elements, each a big-endian size and its bytes.
    for (std::size_t i = 16; i < size;) {
      if (size - i < 4) return ignore("a bundle cut short");
      std::uint32_t len;
      std::memcpy(&len, d + i, 4);
      len = ntohl(len);
      i += 4;
      if (len > size - i || len % 4) return ignore("a bundle cut short");
      packet(d + i, len, at, depth + 1);
      i += len;
    }
    return;
  }
  message(d, size, at);
}

void OscInput::message(const char* d, std::size_t size, std::int64_t at) {
  int err = 0;
  lo_message m = lo_message_deserialise(const_cast<char*>(d), size, &err);
  if (!m) return ignore("a malformed OSC packet of " + std::to_string(size) + " bytes");
  const char* path_c = lo_get_path(const_cast<char*>(d), static_cast<ssize_t>(size));
  const std::string path = path_c ? path_c : "";
  const char* types_c = lo_message_get_types(m);
  const std::string types = types_c ? types_c : "";
  lo_arg** argv = lo_message_get_argv(m);
  auto number = [&](double& v) {
    if (types.size() != 1) return false;
    switch (types[0]) {
      case 'i': v = argv[0]->i; return true;
      case 'f': v = argv[0]->f; return true;
      case 'd': v = argv[0]->d; return true;
      case 'h': v = static_cast<double>(argv[0]->h); return true;
      default: return false;
    }
  };
  double v = 1;
  bool ok = false;
  if (path == prefix_ + "/tap" || path == prefix_ + "/downbeat") {
    ok = types.empty() || (number(v) && std::isfinite(v));
    if (ok && v > 0) {
      if (path == prefix_ + "/tap") tap_.tap(at);
      else control_.downbeat(at);
    }
  } else if (path == prefix_ + "/nudge") {
    ok = number(v) && std::isfinite(v) && std::abs(v) <= 1000;
    if (ok) control_.nudge_ms(v);
  } else if (path == prefix_ + "/source") {
    BeatSourceKind k{};
    ok = types == "s" && parse_beat_source(&argv[0]->s, k);
    if (ok) control_.select(k);
  }
  if (ok) taken_.fetch_add(1);
  else ignore(path + " ," + types + " (want " + prefix_ + "/tap, " + prefix_ + "/downbeat, " + prefix_ + "/nudge MS within 1000 or " + prefix_ +
              "/source audio|link|midi-clock|tap|auto)");
  lo_message_free(m);
}

}  // namespace d2m
