#include "stage_commands.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <stdexcept>

#include "rt/core/error.hpp"
#include "rt/core/executable_path.hpp"
#include "commands.hpp"

namespace d2m::cli {

const char* stage_about(std::string_view name) {
  for (const StageCommand& c : kStageCommands)
    if (name == c.name) return c.about;
  throw std::logic_error("not a stage command: " + std::string(name));
}

std::string executable_beside(const std::string& name) {
  const auto self = executable_path();
  if (self.empty()) throw std::runtime_error("cannot find the running executable (/proc/self/exe)");
  return (self.parent_path() / name).string();
}

void add_stage_command(CLI::App& app, const char* name, char** argv) {
  auto* cmd = app.add_subcommand(name, stage_about(name));
  // Everything after the name, --help too, is d2m-stage's to read.
  cmd->set_help_flag();
  cmd->allow_extras();
  cmd->prefix_command();
  cmd->callback([argv] {
    const std::string stage = executable_beside("d2m-stage");
    execv(stage.c_str(), argv);
    throw std::runtime_error(stage + " (the stage commands' executable) cannot be run: " + std::strerror(errno));
  });
}

int run_cli(const char* about, int argc, char** argv, const std::function<void(CLI::App&)>& add) {
  CLI::App app{about};
  app.require_subcommand(1);
  app.set_version_flag("--version", kVersion);
  add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "d2m: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "d2m: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace d2m::cli
