// Strong integer ids: a VehicleId cannot be passed where an ObjectId is expected.
#pragma once

#include <compare>
#include <cstdint>
#include <functional>

namespace autocast {

template <class Tag>
struct StrongId {
  std::int32_t value = -1;  // -1 = invalid / unset

  constexpr bool valid() const { return value >= 0; }
  constexpr auto operator<=>(const StrongId&) const = default;
};

struct VehicleTag {};
struct ObjectTag {};
struct TrackTag {};

using VehicleId = StrongId<VehicleTag>;  // index of a vehicle in the run (stable for its lifetime)
using ObjectId = StrongId<ObjectTag>;    // an object within one vehicle's view
using TrackId = StrongId<TrackTag>;      // a tracker's stable id across frames

}  // namespace autocast

template <class Tag>
struct std::hash<autocast::StrongId<Tag>> {
  std::size_t operator()(const autocast::StrongId<Tag>& id) const noexcept {
    return std::hash<std::int32_t>{}(id.value);
  }
};
