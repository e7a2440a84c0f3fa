#pragma once
// The audio devices PortAudio sees, and choosing one by index or by (part of) its name.
#include <string>
#include <vector>

namespace d2m {

struct AudioDeviceInfo {
  int index = 0;
  std::string name, host_api;
  int max_input_channels = 0, max_output_channels = 0;
  double default_rate = 0;
  bool default_input = false, default_output = false;
};

// Every device PortAudio sees (initialising PortAudio for the call). Throws InputError if PortAudio
// cannot initialise.
std::vector<AudioDeviceInfo> list_audio_devices();

// With PortAudio initialised: the device `spec` names (an index, "default", or a name or part of one),
// with inputs and / or outputs as asked. Throws InputError if none matches.
int find_audio_device(const std::string& spec, bool needs_input, bool needs_output);

}  // namespace d2m
