#pragma once
// Messages with every field drawn at random (finite floats), for round trips and for the
// comparison with node-mavlink.

#include <array>
#include <cstdint>
#include <limits>
#include <random>
#include <string_view>
#include <tuple>
#include <type_traits>

#include "mavlink/messages.hpp"

namespace quadtrack::mavlink::testing {

/// Every message type of the catalogue, for tests that cover them all.
using AllMessages = std::tuple<Heartbeat, SysStatus, AttitudeQuaternion, LocalPositionNed, CommandLong, CommandAck,
                               SetPositionTargetLocalNed, PositionTargetLocalNed, HighresImu, Timesync, HilStateQuaternion,
                               StatusText, Odometry>;

/// Calls f(Message{}) for each of them.
template <typename F>
void forEachMessageType(F&& f) {
  std::apply([&](auto... messages) { (f(messages), ...); }, AllMessages{});
}

template <typename T>
T randomValue(std::mt19937_64& rng) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(std::uniform_real_distribution<double>(-1e3, 1e3)(rng));
  } else if constexpr (std::is_same_v<T, char>) {
    return static_cast<char>(std::uniform_int_distribution<int>('a', 'z')(rng));  // printable, as a text is
  } else if constexpr (sizeof(T) == 8) {
    return std::uniform_int_distribution<T>(std::numeric_limits<T>::min(), std::numeric_limits<T>::max())(rng);
  } else {  // the small types, which uniform_int_distribution does not take
    return static_cast<T>(std::uniform_int_distribution<long long>(std::numeric_limits<T>::min(), std::numeric_limits<T>::max())(rng));
  }
}

// Every field drawn at random.
template <typename Message>
Message randomMessage(std::mt19937_64& rng) {
  Message message;
  Message::visitFields(message, [&](std::string_view, auto& value) {
    using Field = std::remove_reference_t<decltype(value)>;
    if constexpr (std::is_arithmetic_v<Field>) {
      value = randomValue<Field>(rng);
    } else {
      for (auto& element : value) element = randomValue<std::remove_reference_t<decltype(element)>>(rng);
    }
  });
  return message;
}

// Field-by-field equality through visitFields (NaN-free messages only).
template <typename Message>
bool sameFields(const Message& a, const Message& b) {
  bool same = true;
  Message::visitFields(a, [&](std::string_view name, const auto& value) {
    Message::visitFields(b, [&](std::string_view other, const auto& other_value) {
      if constexpr (std::is_same_v<std::decay_t<decltype(value)>, std::decay_t<decltype(other_value)>>) {
        if (name == other && !(value == other_value)) same = false;
      }
    });
  });
  return same;
}

}  // namespace quadtrack::mavlink::testing
