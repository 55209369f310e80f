#pragma once
// A std::vector allocator whose resize() leaves the new elements as the storage was, for element types
// whose objects the allocation itself creates (implicit-lifetime aggregates, trivially destructible).
// Every element grown this way must be assigned before it is read. The list build uses it so that
// each thread writes its own share of the new pair list once, in its own cache, instead of one thread
// first value-initialising the whole tail.
#include <memory>
#include <type_traits>
#include <utility>

namespace demcal::dem {

template <class T>
struct GrowWithoutWriting : std::allocator<T> {
  GrowWithoutWriting() = default;
  template <class U>
  GrowWithoutWriting(const GrowWithoutWriting<U>& /*other*/) noexcept {}  // NOLINT: like std::allocator's

  template <class U>
  void construct(U* /*p*/) noexcept {
    static_assert(std::is_aggregate_v<U> && std::is_trivially_destructible_v<U>,
                  "only implicit-lifetime types may be left unwritten");
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T, class U>
bool operator==(const GrowWithoutWriting<T>& /*a*/, const GrowWithoutWriting<U>& /*b*/) noexcept {
  return true;
}

}  // namespace demcal::dem
