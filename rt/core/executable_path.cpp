#include "executable_path.hpp"

// Set by rt/CMakeLists.txt from the install layout (GNUInstallDirs): the data and module folders relative
// to the installed executables' folder, and the source tree's data folder.
#ifndef D2M_DATA_DIR_FROM_BIN
#define D2M_DATA_DIR_FROM_BIN "../share/d2m"
#endif
#ifndef D2M_MODULE_DIR_FROM_BIN
#define D2M_MODULE_DIR_FROM_BIN "../lib/d2m"
#endif
#ifndef D2M_SOURCE_DATA_DIR
#define D2M_SOURCE_DATA_DIR ""
#endif

namespace d2m {
namespace fs = std::filesystem;

fs::path executable_path() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p;
}

std::vector<fs::path> data_dirs() {
  std::vector<fs::path> dirs;
  if (const fs::path exe = executable_path(); !exe.empty()) {
    dirs.push_back(exe.parent_path() / "data");
    dirs.push_back((exe.parent_path() / D2M_DATA_DIR_FROM_BIN).lexically_normal());
  }
  if (*D2M_SOURCE_DATA_DIR) dirs.emplace_back(D2M_SOURCE_DATA_DIR);
  return dirs;
}

std::vector<fs::path> module_dirs() {
  std::vector<fs::path> dirs;
  if (const fs::path exe = executable_path(); !exe.empty()) {
    dirs.push_back(exe.parent_path());
    dirs.push_back((exe.parent_path() / D2M_MODULE_DIR_FROM_BIN).lexically_normal());
  }
  return dirs;
}

}  // namespace d2m
