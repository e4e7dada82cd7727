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

}  // namespace wren
