// Which groups of settings a render read. A method plans its render from a view of its settings, and the
// view hands out a group only by marking it read (as pbrt-v4's ParameterDictionary marks a parameter
// looked up): an option the user gave whose group no one read did not apply, and the program says so. The
// list of what applies is then what the method actually read, never a list kept beside it.
//
// S lists its groups: `static constexpr auto groups() { return std::tuple{&S::a, &S::b}; }`, each
// member's type a group (options.h: with a kGroup).
#pragma once
#include <set>
#include <string>
#include <tuple>
#include <type_traits>

namespace manylight {

using GroupsRead = std::set<std::string>;

namespace settings_view_detail {
template <class S, class G, class M>
constexpr void takeIfOfType(G S::*& found, M member) {
  if constexpr (std::is_same_v<M, G S::*>) found = member;
}
template <class S, class G>
constexpr G S::*memberOfType() {
  G S::*found = nullptr;
  std::apply([&](auto... members) { (takeIfOfType<S, G>(found, members), ...); }, S::groups());
  return found;
}
template <class S, class G>
constexpr size_t membersOfType() {
  return std::apply([](auto... members) { return (size_t(std::is_same_v<decltype(members), G S::*>) + ... + 0); },
                    S::groups());
}
}  // namespace settings_view_detail

template <class S>
class SettingsView {
 public:
  SettingsView(const S& settings, GroupsRead& read) : settings_(settings), read_(read) {}

  // Group G of the settings, marked read.
  template <class G>
  const G& get() const {
    static_assert(settings_view_detail::membersOfType<S, G>() == 1, "S::groups() must list exactly one G");
    read_.insert(G::kGroup);
    return settings_.*settings_view_detail::memberOfType<S, G>();
  }

 private:
  const S& settings_;
  GroupsRead& read_;
};

}  // namespace manylight
