#include "output_file.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "aa/sim/printable.hpp"

namespace aa::sim {

void throw_write_error(const std::string& path, const std::string& what, int error) {
  throw std::runtime_error(printable(path) + ": cannot write " + what + ": " + std::strerror(error));
}

OutputFile::OutputFile(const std::string& path, std::string what)
    : path_(path), what_(std::move(what)), file_(std::fopen(path.c_str(), "wb")) {
  if (file_ == nullptr) throw_write_error(path_, what_, errno);
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) std::fclose(file_);
}

void OutputFile::write(std::string_view text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) throw_write_error(path_, what_, errno);
}

void OutputFile::close() {
  const bool flushed = std::fflush(file_) == 0;
  const int error = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) throw_write_error(path_, what_, flushed ? errno : error);
}

}  // namespace aa::sim
