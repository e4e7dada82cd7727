// The one rule every fuzz target enforces: bad input is a wren::Error with a
// usable message. A message that is empty or spans lines breaks the CLI's
// contract (one stderr line), so it is turned into a finding.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>

#include "wren/base/error.h"

namespace wren::fuzz {

// Thrown for a broken contract; not a wren::Error, so it escapes the target.
class ContractViolation : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

template <class Body>
void expect_success_or_error(Body&& body) {
  try {
    body();
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.empty() || message.find('\n') != std::string::npos) {
      throw ContractViolation("wren::Error message is not one non-empty line: '" + message + "'");
    }
  }
}

// A file of this process holding `bytes`, for readers that take a path;
// removed when it goes out of scope.
class ScratchFile {
 public:
  ScratchFile(std::string_view stem, std::string_view extension, std::span<const uint8_t> bytes);
  ~ScratchFile();
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace wren::fuzz
