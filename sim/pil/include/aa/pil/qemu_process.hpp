#pragma once
// qemu-system-arm running a firmware image on the MPS2-AN386 (Cortex-M4),
// deterministic (-icount shift=0), its UART0 connected to a TCP socket this
// process listens on at 127.0.0.1 (QEMU connects as the client). The process
// is killed, by its pid, when this object goes.
#include <sys/types.h>

#include <string>

namespace aa::pil {

struct QemuOptions {
  std::string qemu = "qemu-system-arm";
  std::string image;          // fw-pil.elf
  double connect_timeout_s = 30.0;
};

class QemuProcess {
 public:
  explicit QemuProcess(const QemuOptions& options);  // throws std::runtime_error
  ~QemuProcess();
  QemuProcess(const QemuProcess&) = delete;
  QemuProcess& operator=(const QemuProcess&) = delete;

  int fd() const { return fd_; }  // the connected socket, blocking, TCP_NODELAY
  // Waits up to timeout_s for the process to exit; kills it otherwise.
  void stop(double timeout_s = 1.0);

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
};

}  // namespace aa::pil
