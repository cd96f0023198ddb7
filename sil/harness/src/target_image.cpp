#include "arcpilot/sil/target_image.hpp"

#include <stdlib.h>
#include <sys/un.h>

#include <system_error>
#include <thread>

#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/image_flash.hpp"

namespace arcpilot::sil {

namespace fs = std::filesystem;

fs::path default_target_image() { return ARCPILOT_DEFAULT_TARGET_IMAGE; }

std::vector<std::string> qemu_command(const fs::path& qemu, const fs::path& elf, const fs::path& uart_socket,
                                      bool icount) {
  // Without -icount the image runs at full speed and its clock follows the
  // host's. Semihosting text (the image's console) goes to stderr without a chardev.
  std::vector<std::string> cmd{qemu.string(),
                               "-M",
                               kTargetBoard,
                               "-display",
                               "none",
                               "-monitor",
                               "none",
                               "-nodefaults",
                               "-net",
                               "none",
                               "-chardev",
                               "socket,id=can,path=" + uart_socket.string() + ",server=on,wait=off",
                               "-serial",
                               "chardev:can",
                               "-semihosting-config",
                               "enable=on,target=native",
                               "-kernel",
                               elf.string()};
  if (icount) {
    cmd.emplace_back("-icount");
    cmd.emplace_back("shift=0");
  }
  return cmd;
}

TargetImage::~TargetImage() { stop(); }

void TargetImage::start(const TargetOptions& opt, std::span<const std::uint8_t> blob, const fs::path& log) {
  const fs::path image = opt.image.empty() ? default_target_image() : opt.image;
  std::error_code ec;
  if (!fs::is_regular_file(image, ec)) {
    throw tools::Error("board image " + image.string() +
                       " not found (build it with the release preset, or pass --image)");
  }
  std::string tmpl = (fs::temp_directory_path() / "arcpilot-pil-XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) throw tools::Error("cannot create a temporary folder for the board image");
  dir_ = tmpl;
  socket_ = dir_ / "uart0.sock";
  if (socket_.string().size() >= sizeof(sockaddr_un{}.sun_path)) {
    throw tools::Error("temporary folder path too long for a Unix socket: " + dir_.string());
  }
  const fs::path flashed = dir_ / "image.elf";
  tools::flash_blob_into_image(image, blob, flashed);  // checked, verified, or throws
  qemu_.start_command(qemu_command(opt.qemu, flashed, socket_, opt.icount), log);
}

bool TargetImage::wait_listening(std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    std::error_code ec;
    if (fs::is_socket(socket_, ec)) return true;
    if (ended()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::error_code ec;
  return fs::is_socket(socket_, ec);
}

std::optional<std::string> TargetImage::ended() {
  auto e = qemu_.ended();
  if (!e) return std::nullopt;
  return "qemu-system-arm " + *e;
}

void TargetImage::stop() {
  qemu_.stop();
  if (!dir_.empty()) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
    dir_.clear();
  }
}

}  // namespace arcpilot::sil
