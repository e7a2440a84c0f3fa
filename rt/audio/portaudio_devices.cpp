#include "portaudio_devices.hpp"

#include <portaudio.h>

#include <cstdlib>

#include "library_messages.hpp"
#include "rt/core/error.hpp"

namespace d2m {
namespace {

// PortAudio keeps a global reference count: one Pa_Initialize per user, one Pa_Terminate each.
struct PaSession {
  PaSession() {
    route_audio_library_messages();
    const PaError e = Pa_Initialize();
    if (e != paNoError) throw InputError(std::string("PortAudio cannot start: ") + Pa_GetErrorText(e));
  }
  ~PaSession() { Pa_Terminate(); }
};

AudioDeviceInfo info_of(int i) {
  const PaDeviceInfo* d = Pa_GetDeviceInfo(i);
  AudioDeviceInfo a;
  a.index = i;
  a.name = d->name;
  const PaHostApiInfo* h = Pa_GetHostApiInfo(d->hostApi);
  a.host_api = h ? h->name : "?";
  a.max_input_channels = d->maxInputChannels;
  a.max_output_channels = d->maxOutputChannels;
  a.default_rate = d->defaultSampleRate;
  a.default_input = i == Pa_GetDefaultInputDevice();
  a.default_output = i == Pa_GetDefaultOutputDevice();
  return a;
}

}  // namespace

std::vector<AudioDeviceInfo> list_audio_devices() {
  PaSession pa;
  std::vector<AudioDeviceInfo> out;
  const int n = Pa_GetDeviceCount();
  for (int i = 0; i < n; ++i) out.push_back(info_of(i));
  return out;
}

int find_audio_device(const std::string& spec, bool needs_input, bool needs_output) {
  const int n = Pa_GetDeviceCount();
  auto fits = [&](int i) {
    const PaDeviceInfo* d = Pa_GetDeviceInfo(i);
    return (!needs_input || d->maxInputChannels > 0) && (!needs_output || d->maxOutputChannels > 0);
  };
  int idx = -1;
  char* end = nullptr;
  const long as_number = std::strtol(spec.c_str(), &end, 10);
  if (spec == "default") {
    idx = needs_input ? Pa_GetDefaultInputDevice() : Pa_GetDefaultOutputDevice();
  } else if (!spec.empty() && end && *end == '\0') {
    if (as_number >= 0 && as_number < n) idx = static_cast<int>(as_number);
  } else {
    for (int i = 0; i < n && idx < 0; ++i)
      if (std::string(Pa_GetDeviceInfo(i)->name).find(spec) != std::string::npos && fits(i)) idx = i;
  }
  const char* what = needs_input && needs_output ? "audio device with inputs and outputs" : needs_input ? "audio input device" : "audio output device";
  if (idx < 0 || idx >= n) throw InputError(std::string("no ") + what + " matches \"" + spec + "\" (see d2m devices)");
  return idx;
}

}  // namespace d2m
