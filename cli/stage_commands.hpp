#pragma once
// The commands that drive a stage (audio devices and JACK, the viewer's window, the web server) are
// built into d2m-stage, a second executable beside d2m. The offline commands (analyze, beats, dance ...)
// then start without loading the two dozen libraries only those need: about 10 ms a start, as long as
// the analysis of a ten-second song takes. d2m lists them in its help and, when one is called, hands
// the whole command line over to d2m-stage (exec: same process, same exit code and signals).
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <string_view>

namespace d2m::cli {

struct StageCommand {
  const char* name;
  const char* about;
};
inline constexpr StageCommand kStageCommands[] = {
    {"demo", "The main job on built-in defaults: the built-in song danced by the shipped CMU salsa library"},
    {"live", "Dance live to a JACK port, an audio device or a file played in real time"},
    {"play", "Play a song into JACK in real time (a player client for tests and rehearsals)"},
    {"devices", "List the audio devices and host APIs PortAudio sees"},
    {"view", "Watch a BVH dance (with its song), or render it to PNG without a screen"},
    {"serve", "Web application: upload a song, watch the dance with it, download the BVH"},
    {"latency", "Measure your rig and d2m on it: round trip, beat detection and prediction, callback load"},
};

// The command's line in the help; the name must be in kStageCommands.
const char* stage_about(std::string_view name);
// In d2m: the stage command `name`, listed, handing over to d2m-stage when called.
void add_stage_command(CLI::App& app, const char* name, char** argv);
// The file `name` in the running executable's folder.
std::string executable_beside(const std::string& name);
// d2m's top level (one subcommand required, --version), with the subcommands `add` registers, parsed
// and run with d2m's exit codes: 0 ok, 2 bad usage or bad input, 1 internal failure.
int run_cli(const char* about, int argc, char** argv, const std::function<void(CLI::App&)>& add);

}  // namespace d2m::cli
