// Outputs are written to a temporary name beside the target and renamed into
// place on commit, so that a failure never leaves a half-written file.
#pragma once

#include <filesystem>
#include <fstream>
#include <span>
#include <string_view>

namespace wren {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  // Flushes, checks the stream and renames to the target; throws Error(io).
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Whole-file helpers built on AtomicFile.
void write_file_atomic(const std::filesystem::path& path, std::string_view text);
void write_file_atomic(const std::filesystem::path& path, std::span<const std::byte> bytes);

}  // namespace wren
