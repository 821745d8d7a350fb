// Member functions as events, for any engine with schedule(delay, fn, context, arg, priority)
// and schedule_at(time, ...): `engine.schedule<&Cell::on_done>(delay, this)` stores a plain
// function pointer that calls the member, with no wrapper object. An engine derives from
// MemberEvents<Engine> and brings these overloads in with `using`.
#pragma once

#include <cstdint>

namespace hrcsim::sim::detail {

template <class Engine> class MemberEvents {
public:
  template <auto Method, class T>
  auto schedule(double delay, T* object, std::uint64_t arg = 0, int priority = 0) {
    return self().schedule(delay, &call_member<Method, T>, object, arg, priority);
  }
  template <auto Method, class T>
  auto schedule_at(double time, T* object, std::uint64_t arg = 0, int priority = 0) {
    return self().schedule_at(time, &call_member<Method, T>, object, arg, priority);
  }

private:
  Engine& self() { return static_cast<Engine&>(*this); }
  template <auto Method, class T> static void call_member(void* object, std::uint64_t arg) {
    (static_cast<T*>(object)->*Method)(arg);
  }
};

} // namespace hrcsim::sim::detail
