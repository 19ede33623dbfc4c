// SPDX-License-Identifier: MIT
#include "sibling.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>

#include "cli.hpp"

extern char** environ;

namespace signts::tools {
namespace {
std::vector<char*> make_argv(const std::string& path, const std::vector<std::string>& args) {
  std::vector<char*> v;
  v.push_back(const_cast<char*>(path.c_str()));
  for (const auto& a : args) v.push_back(const_cast<char*>(a.c_str()));
  v.push_back(nullptr);
  return v;
}
}  // namespace

std::string sibling_path(const std::string& name) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return name;  // fall back to PATH
  return (self.parent_path() / name).string();
}

int exec_sibling(const std::string& name, const std::vector<std::string>& args) {
  const std::string path = sibling_path(name);
  auto argv = make_argv(path, args);
  ::execv(path.c_str(), argv.data());
  return fail(name, "cannot start " + path + ": " + std::strerror(errno), kExitInternal);
}

int run_sibling(const std::string& name, const std::vector<std::string>& args) {
  const std::string path = sibling_path(name);
  auto argv = make_argv(path, args);
  pid_t pid = 0;
  if (const int e = ::posix_spawn(&pid, path.c_str(), nullptr, nullptr, argv.data(), environ); e != 0)
    return fail(name, "cannot start " + path + ": " + std::strerror(e), kExitInternal);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return kExitInternal;
  return WIFEXITED(status) ? WEXITSTATUS(status) : kExitInternal;
}

}  // namespace signts::tools
