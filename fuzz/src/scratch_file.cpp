#include <unistd.h>

#include <fstream>

#include "checked_error.h"

namespace wren::fuzz {

ScratchFile::ScratchFile(std::string_view stem, std::string_view extension,
                         std::span<const uint8_t> bytes) {
  // One name per process and reader: libFuzzer runs inputs one after another.
  path_ = std::filesystem::temp_directory_path() /
          (std::string("wren-fuzz-") + std::string(stem) + "-" + std::to_string(::getpid()) +
           std::string(extension));
  std::ofstream out(path_, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write the fuzz scratch file " + path_.string());
}

ScratchFile::~ScratchFile() {
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

}  // namespace wren::fuzz
