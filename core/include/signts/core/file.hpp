// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "signts/core/result.hpp"

namespace signts::core {

/// Reads a whole file ("-" = standard input). Errors name the file.
Result<std::vector<std::uint8_t>> read_file(const std::string& path);
/// Reads a whole text file.
Result<std::string> read_text_file(const std::string& path);

/// A whole file's bytes, read-only: a regular file is mapped (its pages are
/// the page cache's: no copy, and no fresh memory to fault in), anything else
/// ("-", a pipe, a device) is read as read_file() does. Errors name the file.
/// For a file read through at once (mux's motion): a file another process
/// truncates while it is mapped would fault on the pages it lost.
class FileBytes {
 public:
  static Result<FileBytes> open(const std::string& path);
  FileBytes(FileBytes&& o) noexcept;
  FileBytes& operator=(FileBytes&&) = delete;
  FileBytes(const FileBytes&) = delete;
  ~FileBytes();
  std::span<const std::uint8_t> bytes() const { return {data_, size_}; }

 private:
  FileBytes() = default;
  std::vector<std::uint8_t> read_;  // not mapped
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;
};

/// An output file written under a temporary name in the same directory and
/// renamed to its final name by commit(). If commit() is never called (an
/// error path, an exception), the destructor removes the temporary, so a
/// failed run never leaves a half-written file under the final name.
/// Path "-" writes straight to standard output. A symbolic link is followed:
/// the file it points to is replaced and the link stays (as cp, ffmpeg and
/// tsp write through it), and an existing file keeps its permission bits.
class AtomicFile {
 public:
  static Result<AtomicFile> create(const std::string& path);
  AtomicFile(AtomicFile&& o) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  ~AtomicFile();

  Result<void> write(const void* data, std::size_t size);
  Result<void> write(const std::vector<std::uint8_t>& b) { return write(b.data(), b.size()); }
  Result<void> write(const std::string& s) { return write(s.data(), s.size()); }
  /// Flushes, closes and renames onto the final path.
  Result<void> commit();
  const std::string& path() const { return path_; }
  std::FILE* handle() { return f_; }

 private:
  AtomicFile(std::string path, std::string tmp, std::FILE* f, std::string target = {})
      : path_(std::move(path)), tmp_(std::move(tmp)), target_(std::move(target)), f_(f) {}
  std::string path_;
  std::string tmp_;     // empty for stdout
  std::string target_;  // what the rename replaces: path_, or the file a symbolic link at path_ names
  std::FILE* f_ = nullptr;
  bool committed_ = false;
};

/// True when `a` and `b` name the same file: the same device and inode when both
/// exist (a hard link, "./x" and "x"), else the same path once made absolute and
/// normal. "-" (standard input/output) is never the same file.
bool same_file(const std::string& a, const std::string& b);
/// InvalidArgument when `output` is the same file as `input` (same_file()): a
/// command would replace its own input ("OUT is the input file: give another -o").
/// For every command that writes a file from one it reads; the caller maps the
/// error to a usage error.
Result<void> check_output_is_not_input(const std::string& output, const std::string& input,
                                       std::string_view option = "-o");
/// A command's outputs, as (option, path) pairs, an empty path for one not
/// given: InvalidArgument when two name the same file (or both standard output,
/// "-"). Two outputs on one name would share its temporary and leave a mix of
/// both under it (demux -o F --es F).
Result<void> check_outputs_differ(const std::vector<std::pair<std::string, std::string>>& outputs);

/// Writes bytes to `path` atomically (see AtomicFile).
Result<void> write_file_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes);
Result<void> write_text_atomic(const std::string& path, const std::string& text);

/// A scratch file or directory (standard input spooled for a reader that needs
/// a path) that a SIGINT, SIGTERM, SIGHUP or SIGQUIT must not leave behind:
/// removed then as AtomicFile's temporaries are (directories with rmdir, after
/// every file). False when it cannot be tracked (32 at once, under 1 KiB).
/// The owner removes it itself on a normal end, then calls forget_on_signal().
bool remove_on_signal(const std::string& path, bool directory = false);
void forget_on_signal(const std::string& path);

}  // namespace signts::core
