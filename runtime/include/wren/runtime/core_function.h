// A non-owning reference to a callable `void(int core_id)`: what
// ClusterTeam::fork() runs on every core. Cheaper than std::function (no
// allocation, no copy); valid only while the referenced callable lives, which
// fork() guarantees because it returns only after every core has finished.
#pragma once

#include <concepts>
#include <memory>
#include <type_traits>

namespace wren::runtime {

class CoreFunction {
 public:
  template <typename F>
  requires std::invocable<F&, int> &&(!std::same_as<std::remove_cvref_t<F>, CoreFunction>)
      CoreFunction(F&& f)  // NOLINT(google-explicit-constructor): meant to wrap lambdas implicitly
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_(&invoke<std::remove_reference_t<F>>) {}

  void operator()(int core_id) const { call_(object_, core_id); }

 private:
  template <typename F>
  static void invoke(void* object, int core_id) {
    (*static_cast<F*>(object))(core_id);
  }

  void* object_;
  void (*call_)(void*, int);
};

}  // namespace wren::runtime
