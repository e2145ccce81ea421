#include "robots/epuck/rm41.h"

#include <numbers>

namespace habanero::epuck {

std::array<double, 8> rm41_proximity_angles() {
  constexpr double pi = std::numbers::pi;
  return {pi / 10.5884, pi / 3.5999, pi / 2,      pi / 1.2,
          pi / 0.8571,  pi / 0.6667, pi / 0.5806, pi / 0.5247};
}

}  // namespace habanero::epuck
