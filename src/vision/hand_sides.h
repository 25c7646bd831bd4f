// Which hand is which: each hand takes its more likely side, and of two hands
// claiming one side the less confident one takes the other.
#pragma once

#include <vector>

namespace wc::vision {

// `right_scores[i]` = P(hand i is the right hand). Returns, per hand, true for
// right. At most one hand per side when there are two hands.
std::vector<bool> AssignSides(const std::vector<double>& right_scores);

}  // namespace wc::vision
