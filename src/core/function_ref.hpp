#pragma once
// A non-owning reference to a callable (as C++26's std::function_ref): two pointers, never
// allocates. For callbacks that are called while the callee's caller holds the callable, such as
// the visitor of a snapshot's pieces (std::function would allocate for a lambda that captures
// more than two pointers, in every sample).
#include <memory>
#include <type_traits>
#include <utility>

namespace granshear {

template <class Signature>
class FunctionRef;

template <class R, class... Args>
class FunctionRef<R(Args...)> {
 public:
  template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, FunctionRef> &&
                                              std::is_invocable_r_v<R, F&, Args...>>>
  FunctionRef(F&& f) noexcept  // NOLINT: implicit, as std::function's
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_([](void* o, Args... args) -> R {
          return (*static_cast<std::remove_reference_t<F>*>(o))(std::forward<Args>(args)...);
        }) {}

  R operator()(Args... args) const { return call_(object_, std::forward<Args>(args)...); }

 private:
  void* object_;
  R (*call_)(void*, Args...);
};

}  // namespace granshear
