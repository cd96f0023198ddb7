#include "arcpilot/sil/plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <string>

namespace arcpilot::sil {

std::filesystem::path plot_dir() {
  if (const char* env = std::getenv("ARCPILOT_PLOT_DIR"); env != nullptr && *env) return env;
  return std::filesystem::path(ARCPILOT_SOURCE_DIR) / "sil" / "plot";
}

void run_plot(const std::string& script, const std::vector<std::string>& args) {
  run_python_script(plot_dir() / script, args);
}

void plot_run_into(const std::filesystem::path& scenario_toml, const std::filesystem::path& trajectories_csv,
                   const std::filesystem::path& out_dir) {
  namespace fs = std::filesystem;
  const fs::path tmp = out_dir / (".partial-" + std::to_string(getpid()) + "-plots");
  struct Remove {
    fs::path p;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } remove{tmp};
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec))
    throw tools::Error("cannot plot: cannot create " + tmp.string() + ": " + ec.message());
  run_plot("plot_run.py", {scenario_toml.string(), trajectories_csv.string(), tmp.string()});
  for (const char* png : {"trajectories.png", "tracking.png"}) {
    fs::rename(tmp / png, out_dir / png, ec);
    if (ec) throw tools::Error("cannot plot: " + (out_dir / png).string() + ": " + ec.message());
  }
}

void run_python_script(const std::filesystem::path& script, const std::vector<std::string>& args) {
  const std::string python = ARCPILOT_PYTHON;
  const std::string path = script.string();
  if (access(python.c_str(), X_OK) != 0)
    throw tools::Error("cannot plot: " + python + " not found (apt-get install python3)");
  if (access(path.c_str(), R_OK) != 0) throw tools::Error("cannot plot: plot script " + path + " not found");
  std::vector<std::string> argv_s{python, path};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw tools::Error("cannot start " + python);
  if (pid == 0) {
    execv(python.c_str(), argv.data());
    _exit(127);
  }
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
  if (code == 3)
    throw tools::Error("cannot plot: matplotlib is not importable by " + python +
                       " (apt-get install python3-matplotlib)");
  if (code != 0)
    throw tools::Error("plot script " + script.filename().string() + " failed (exit " + std::to_string(code) + ")");
}

}  // namespace arcpilot::sil
