// d2m builtin-library: the project's own dancer, so everything runs with no mocap.
#include <string>

#include "builtin_files.hpp"
#include "commands.hpp"

namespace d2m::cli {

void add_builtin_library(CLI::App& app) {
  auto* cmd = app.add_subcommand("builtin-library", "Write the built-in dancer's clips (BVH) and their database");
  static std::string dir = "d2m-builtin";
  cmd->add_option("-o,--output", dir, "Output folder")->capture_default_str();
  cmd->callback([] { write_builtin(dir, false); });
}

}  // namespace d2m::cli
