#include "arcpilot/target/qemu_run.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <vector>

#include "arcpilot/tools/error.hpp"

extern char** environ;

namespace arcpilot::target {

QemuResult run_image(const std::filesystem::path& elf, const QemuOptions& opt) {
  if (!std::filesystem::exists(elf)) throw tools::Error("image not found: " + elf.string());
  std::vector<std::string> args = {opt.qemu.string(),
                                   "-M",
                                   "mps2-an386",
                                   "-display",
                                   "none",
                                   "-serial",
                                   "none",
                                   "-monitor",
                                   "none",
                                   "-chardev",
                                   "stdio,id=semi",
                                   "-semihosting-config",
                                   "enable=on,target=native,chardev=semi"};
  if (opt.icount) args.insert(args.end(), {"-icount", "shift=0"});
  args.insert(args.end(), {"-kernel", elf.string()});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int outp[2], errp[2];
  if (pipe(outp) != 0 || pipe(errp) != 0) throw tools::Error("pipe failed");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, outp[1], 1);
  posix_spawn_file_actions_adddup2(&fa, errp[1], 2);
  posix_spawn_file_actions_addclose(&fa, outp[0]);
  posix_spawn_file_actions_addclose(&fa, errp[0]);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(outp[1]);
  close(errp[1]);
  if (rc != 0) {
    close(outp[0]);
    close(errp[0]);
    throw tools::Error("cannot run " + opt.qemu.string());
  }

  QemuResult out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(opt.timeout_s);
  pollfd fds[2] = {{outp[0], POLLIN, 0}, {errp[0], POLLIN, 0}};
  std::string* sinks[2] = {&out.output, &out.diagnostics};
  int open_fds = 2;
  bool timed_out = false;
  while (open_fds > 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    if (poll(fds, 2, static_cast<int>(left.count())) < 0) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      char buf[4096];
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(n));
      } else {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  if (timed_out) kill(pid, SIGKILL);
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  int status = 0;
  waitpid(pid, &status, 0);
  if (timed_out)
    throw tools::Error("qemu timed out after " + std::to_string(opt.timeout_s) + " s running " + elf.string());
  if (!WIFEXITED(status)) throw tools::Error("qemu died by a signal running " + elf.string());
  out.exit_code = WEXITSTATUS(status);
  return out;
}

}  // namespace arcpilot::target
