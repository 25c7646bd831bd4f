// Side assignment of the tracked hands (see hand_sides.h).
#include "vision/hand_sides.h"

#include <cmath>

namespace wc::vision {

std::vector<bool> AssignSides(const std::vector<double>& right_scores) {
  std::vector<bool> right(right_scores.size());
  for (size_t i = 0; i < right_scores.size(); ++i) right[i] = right_scores[i] >= 0.5;
  if (right_scores.size() == 2 && right[0] == right[1]) {
    const double c0 = std::fabs(right_scores[0] - 0.5);
    const double c1 = std::fabs(right_scores[1] - 0.5);
    const size_t weaker = c0 >= c1 ? 1 : 0;
    right[weaker] = !right[weaker];
  }
  return right;
}

}  // namespace wc::vision
