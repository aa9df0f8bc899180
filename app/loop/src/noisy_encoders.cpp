#include "vbc/app/loop/noisy_encoders.hpp"

#include <visp3/core/vpExponentialMap.h>

namespace vbc::app {

vpHomogeneousMatrix NoisyEncoders::b_M_e() const {
  // e_J_e maps joint rates to the flange twist in the flange frame: the offset dq moves the
  // flange by that twist over unit time.
  return arm_.b_M_e() * vpExponentialMap::direct(arm_.e_J_e() * dq_, 1.0);
}

}  // namespace vbc::app
