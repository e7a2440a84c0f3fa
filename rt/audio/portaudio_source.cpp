#include "portaudio_source.hpp"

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

PortAudioSource::PortAudioSource(const std::string& device, double rate, int period) : rate_(rate), period_(period) {
  route_audio_library_messages();
  const PaError e = Pa_Initialize();
  if (e != paNoError) throw InputError(std::string("PortAudio cannot start: ") + Pa_GetErrorText(e));
  try {
    const int n = Pa_GetDeviceCount();
    int idx = -1;
    char* end = nullptr;
    const long as_number = std::strtol(device.c_str(), &end, 10);
    if (device == "default") {
      idx = Pa_GetDefaultInputDevice();
    } else if (!device.empty() && end && *end == '\0') {
      if (as_number >= 0 && as_number < n) idx = static_cast<int>(as_number);
    } else {
      for (int i = 0; i < n && idx < 0; ++i)
        if (std::string(Pa_GetDeviceInfo(i)->name).find(device) != std::string::npos && Pa_GetDeviceInfo(i)->maxInputChannels > 0) idx = i;
    }
    if (idx < 0 || idx >= n) throw InputError("no audio input device matches \"" + device + "\" (see d2m devices)");
    const PaDeviceInfo* d = Pa_GetDeviceInfo(idx);
    if (d->maxInputChannels < 1) throw InputError(std::string("audio device \"") + d->name + "\" has no inputs");
    name_ = d->name;
    channels_ = d->maxInputChannels >= 2 ? 2 : 1;
    PaStreamParameters in{};
    in.device = idx;
    in.channelCount = channels_;
    in.sampleFormat = paFloat32 | paNonInterleaved;
    in.suggestedLatency = d->defaultLowInputLatency;
    PaStream* s = nullptr;
    const PaError oe = Pa_OpenStream(&s, &in, nullptr, rate, static_cast<unsigned long>(period), paNoFlag, 
                                     [](const void* i, void* o, unsigned long f, const PaStreamCallbackTimeInfo* t, PaStreamCallbackFlags fl, void* a) {
                                       return PortAudioSource::on_audio(i, o, f, t, fl, a);
                                     },
                                     this);
    if (oe != paNoError) throw InputError("cannot open audio device \"" + name_ + "\": " + Pa_GetErrorText(oe));
    stream_ = s;
  } catch (...) {
    Pa_Terminate();
    throw;
  }
}

PortAudioSource::~PortAudioSource() {
  stop();
  if (stream_) Pa_CloseStream(static_cast<PaStream*>(stream_));
  Pa_Terminate();
}

void PortAudioSource::start(AudioCallback cb) {
  callback_ = std::move(cb);
  const PaError e = Pa_StartStream(static_cast<PaStream*>(stream_));
  if (e != paNoError) throw InputError("cannot start audio device \"" + name_ + "\": " + Pa_GetErrorText(e));
}

void PortAudioSource::stop() {
  if (stream_ && Pa_IsStreamActive(static_cast<PaStream*>(stream_)) == 1) Pa_StopStream(static_cast<PaStream*>(stream_));
}

bool PortAudioSource::alive() const { return stream_ && Pa_IsStreamActive(static_cast<PaStream*>(stream_)) == 1; }

int PortAudioSource::on_audio(const void* in, void*, unsigned long frames, const void*, unsigned long flags, void* arg) {
  auto* self = static_cast<PortAudioSource*>(arg);
  if (flags & (paInputOverflow | paInputUnderflow)) self->xruns_.fetch_add(1);
  if (in && self->callback_) self->callback_(static_cast<const float* const*>(in), self->channels_, static_cast<int>(frames), 0);
  return paContinue;
}

}  // namespace d2m
