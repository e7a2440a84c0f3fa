#include "library_messages.hpp"

#include <alsa/asoundlib.h>
#include <jack/jack.h>

#include <atomic>
#include <cstdarg>
#include <cstdio>

namespace d2m {
namespace {

std::atomic<bool> g_verbose{false};

void alsa_message(const char* file, int line, const char* function, int err, const char* fmt, ...) {
  if (!g_verbose.load(std::memory_order_relaxed)) return;
  char text[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(text, sizeof text, fmt, ap);
  va_end(ap);
  std::fprintf(stderr, "d2m: alsa: %s (%s:%d %s%s%s)\n", text, file, line, function, err ? ": " : "", err ? snd_strerror(err) : "");
}

void jack_message(const char* text) {
  if (g_verbose.load(std::memory_order_relaxed)) std::fprintf(stderr, "d2m: jack: %s\n", text);
}

}  // namespace

void set_audio_library_verbose(bool verbose) { g_verbose = verbose; }

void route_audio_library_messages() {
  snd_lib_error_set_handler(&alsa_message);
  jack_set_error_function(&jack_message);
  jack_set_info_function(&jack_message);
}

}  // namespace d2m
