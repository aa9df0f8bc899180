#pragma once
// Numbers out of JSON with a range check: nlohmann-json's get<int>() (and value()) casts a
// floating-point value to the integer type as it is, and 1e21 or -1.5 into an int or uint64 is
// undefined behaviour (found by fuzzing model.json, tests/fuzz/regressions/model_json/).

#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

namespace vbc::policy::detail {

/// `v` as T; for an integral T, a floating-point `v` must lie in T's range (then it truncates,
/// as get<T>() does). @throws std::out_of_range naming the value; nlohmann's type_error for a
/// value that is not a number.
template <typename T>
T get_number(const nlohmann::json& v) {
  static_assert(std::is_arithmetic_v<T>);
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (v.is_number_float()) {
      const double d = v.get<double>();
      // T's max + 1 is a power of two, exact in a double; max itself may round up.
      const double above = static_cast<double>(std::numeric_limits<T>::max() / 2 + 1) * 2.0;
      if (!(d >= static_cast<double>(std::numeric_limits<T>::lowest()) && d < above)) {
        throw std::out_of_range(v.dump() + " is out of range");
      }
    }
  }
  return v.get<T>();
}

}  // namespace vbc::policy::detail
