#include "aa/pil/qemu_process.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

extern char** environ;

namespace aa::pil {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("pil: " + what + (errno != 0 ? std::string(": ") + std::strerror(errno) : std::string()));
}

// A listening socket on 127.0.0.1 at a port the kernel picks.
int listen_loopback(int& port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) fail("socket");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 1) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    fail("listen on 127.0.0.1");
  }
  port = ntohs(addr.sin_port);
  return fd;
}

}  // namespace

QemuProcess::QemuProcess(const QemuOptions& options) {
  if (::access(options.image.c_str(), R_OK) != 0) fail("firmware image " + options.image);
  int port = 0;
  const int listener = listen_loopback(port);
  const std::string chardev = "socket,id=link,host=127.0.0.1,port=" + std::to_string(port) + ",nodelay=on";
  std::vector<std::string> args = {options.qemu, "-M", "mps2-an386", "-icount", "shift=0", "-display", "none",
                                   "-monitor", "none", "-chardev", chardev, "-serial", "chardev:link",
                                   "-kernel", options.image};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  errno = 0;
  if (const int rc = ::posix_spawnp(&pid_, options.qemu.c_str(), nullptr, nullptr, argv.data(), environ); rc != 0) {
    ::close(listener);
    errno = rc;
    fail("cannot start " + options.qemu);
  }
  pollfd p{listener, POLLIN, 0};
  const int wait_ms = static_cast<int>(options.connect_timeout_s * 1000.0);
  const int ready = ::poll(&p, 1, wait_ms);
  if (ready <= 0) {
    ::close(listener);
    stop(0.0);
    errno = 0;
    fail(options.qemu + " did not connect to the link socket within " + std::to_string(options.connect_timeout_s) + " s");
  }
  fd_ = ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
  ::close(listener);
  if (fd_ < 0) fail("accept");
  const int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

void QemuProcess::stop(double timeout_s) {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (pid_ <= 0) return;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (::waitpid(pid_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() >= until) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  pid_ = -1;
}

QemuProcess::~QemuProcess() { stop(0.0); }

}  // namespace aa::pil
