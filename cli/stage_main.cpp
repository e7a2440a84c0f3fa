// d2m-stage: the stage commands of d2m (stage_commands.hpp), which d2m hands over to with its own
// command line, so that usage and errors read as d2m's.
#include "commands.hpp"
#include "stage_commands.hpp"

int main(int argc, char** argv) {
  using namespace d2m::cli;
  return run_cli("d2m: makes a 3D character dance to music, live or offline (the stage commands)", argc, argv, [](CLI::App& app) {
    add_demo(app);
    add_live(app);
    add_play(app);
    add_devices(app);
    add_view(app);
    add_serve(app);
    add_latency(app);
  });
}
