#include "manikin/helper_file.hpp"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include <dlfcn.h>
#include <unistd.h>

namespace manikin {

std::string find_helper_file(const std::string& name, const char* env, bool executable) {
  namespace fs = std::filesystem;
  if (env)
    if (const char* given = std::getenv(env); given && *given) return given;
  std::vector<fs::path> folders;
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&find_helper_file), &info) != 0 && info.dli_fname && *info.dli_fname) {
    std::error_code ec;
    const fs::path image = fs::canonical(info.dli_fname, ec);
    if (!ec) folders.push_back(image.parent_path());
  }
  {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) folders.push_back(self.parent_path());
  }
#ifdef MANIKIN_BIN_DIR
  folders.emplace_back(MANIKIN_BIN_DIR);
#endif
  for (const fs::path& f : folders) {
    const fs::path p = f / name;
    if (::access(p.c_str(), executable ? X_OK : R_OK) == 0) return p.string();
  }
  return "";
}

}  // namespace manikin
