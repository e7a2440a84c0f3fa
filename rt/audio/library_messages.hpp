#pragma once
// ALSA and JACK print their own complaints to stderr (62 lines of "cannot find card '0'" and
// "JackShmReadWritePtr" on a machine without a sound card or a JACK server) before d2m can say the one
// thing that matters. They are routed through here: dropped, or with `verbose` printed as
// "d2m: alsa: ..." / "d2m: jack: ...". Call before PortAudio or JACK is first used.
namespace d2m {

void route_audio_library_messages();
void set_audio_library_verbose(bool verbose);

}  // namespace d2m
