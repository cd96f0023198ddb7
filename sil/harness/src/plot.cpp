#include "arcpilot/sil/plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

namespace arcpilot::sil {

std::filesystem::path plot_dir() {
  if (const char* env = std::getenv("ARCPILOT_PLOT_DIR"); env != nullptr && *env) return env;
  return std::filesystem::path(ARCPILOT_SOURCE_DIR) / "sil" / "plot";
}

bool run_plot(const std::string& script, const std::vector<std::string>& args, std::string& error) {
  const std::string python = ARCPILOT_PYTHON;
  const std::string path = (plot_dir() / script).string();
  if (access(python.c_str(), X_OK) != 0) {
    error = "cannot plot: " + python + " not found (apt-get install python3)";
    return false;
  }
  if (access(path.c_str(), R_OK) != 0) {
    error = "cannot plot: plot script " + path + " not found";
    return false;
  }
  std::vector<std::string> argv_s{python, path};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    error = "cannot start " + python;
    return false;
  }
  if (pid == 0) {
    execv(python.c_str(), argv.data());
    _exit(127);
  }
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
  if (code == 0) return true;
  if (code == 3) error = "cannot plot: matplotlib is not importable by " + python + " (apt-get install python3-matplotlib)";
  else error = "plot script " + script + " failed (exit " + std::to_string(code) + ")";
  return false;
}

}  // namespace arcpilot::sil
