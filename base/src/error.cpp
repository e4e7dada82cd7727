#include "wren/base/error.h"

namespace wren {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::internal: return "internal";
    case ErrorCode::usage: return "usage";
    case ErrorCode::io: return "io";
    case ErrorCode::invalid_model: return "invalid_model";
    case ErrorCode::invalid_data: return "invalid_data";
    case ErrorCode::does_not_fit: return "does_not_fit";
    case ErrorCode::invalid_plan: return "invalid_plan";
    case ErrorCode::mismatch: return "mismatch";
    case ErrorCode::invalid_config: return "invalid_config";
  }
  return "unknown";
}

std::string escape_control_chars(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\r') {
      out += "\\r";
    } else if ((u < 0x20 && ch != '\t') || u == 0x7f) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace wren
