// Subscribing a member function to an LCM channel without LCM's member-function overload.
//
// Why: lcm::LCM::subscribe(channel, &Class::method, object) stores the object and the
// pointer-to-member in an LCMMHUntypedSubscription (polymorphic: lcm::Subscription has a virtual
// destructor) and calls `(subs->handler->*subs->handlerMethod)(...)` in lcm-cpp-impl.hpp. g++
// (seen with 12.2, Debian 12) miscompiles that expression under -fsanitize=vptr (part of
// -fsanitize=undefined): the vptr check of `subs` in the non-virtual branch of the
// pointer-to-member call reads a register that only the virtual branch loads. The check then
// looks at whatever the caller left there (liblcm's dispatch loop) and reports "member access
// within address ... which does not point to an object of type 'LCMMHUntypedSubscription'";
// with recovery it even loads the method pointer from that address and crashes. clang, and g++
// without -fsanitize=vptr, compile it correctly; the object is intact. A 15-line reproducer
// without LCM is in docs/hardening.md.
//
// subscribeMethod() goes through LCM's subscribeFunction() (present, with this signature, in
// LCM 1.3 and 1.4) and a static trampoline that names the method at compile time, so no
// pointer-to-member is called through a polymorphic object. Same dispatch, same thread, same
// order as subscribe(); the returned Subscription is LCM's, to pass to LCM::unsubscribe().
#pragma once

#include <string>

#include <lcm/lcm-cpp.hpp>

namespace robust_grasp_primitive {
namespace lcm_io {

/// A raw (undecoded) message handler: the signature LCM's untyped subscriptions call.
template <class T>
using RawHandler = void (T::*)(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

namespace detail {
template <class T, RawHandler<T> Method>
void dispatchRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel, T* object) {
  (object->*Method)(rbuf, channel);
}
}  // namespace detail

/// Calls `(object->*Method)(rbuf, channel)` for every message on `channel` (a regular
/// expression, as for LCM::subscribe) during lcm.handle*(). Returns nullptr when LCM refuses
/// (e.g. an LCM instance that is not good()).
template <class T, RawHandler<T> Method>
lcm::Subscription* subscribeMethod(lcm::LCM& lcm, const std::string& channel, T* object) {
  return lcm.subscribeFunction(channel, &detail::dispatchRaw<T, Method>, object);
}

}  // namespace lcm_io
}  // namespace robust_grasp_primitive
