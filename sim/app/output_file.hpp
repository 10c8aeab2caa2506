#pragma once
// A file aa-sim writes (CSV, summary). Every write error (a full disk,
// /dev/full, a file under /proc) throws a std::runtime_error naming the file,
// at the write that failed or at close(): a run never exits 0 with an output
// missing.
#include <cstdio>
#include <string>
#include <string_view>

namespace aa::sim {

// "<path>: cannot write <what>: <strerror(error)>", the path made printable.
[[noreturn]] void throw_write_error(const std::string& path, const std::string& what, int error);

class OutputFile {
 public:
  // what names the file in messages, e.g. "the CSV file".
  OutputFile(const std::string& path, std::string what);
  ~OutputFile();  // unchecked close, after an error elsewhere; close() is the checked end
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view text);
  // Flushes and closes; throws if any byte did not reach the file.
  void close();

 private:
  std::string path_;
  std::string what_;
  std::FILE* file_;
};

}  // namespace aa::sim
