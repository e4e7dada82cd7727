#include "wren/kernels/kernel_id.h"

namespace wren::kernels {

std::optional<KernelId> kernel_id_from_name(std::string_view name) {
  for (const auto& info : kKernelTable) {
    if (info.name == name) return info.id;
  }
  return std::nullopt;
}

}  // namespace wren::kernels
