// The simulator's internal stages, exposed for tests and tools: the plan of
// videos (subjects, activities, durations, seeds) and the ground truth of one
// video before the keypoint estimator sees it.
#pragma once

#include <string>
#include <vector>

#include "sim/activities.h"
#include "sim/motion.h"
#include "wristcompass/simulate.h"

namespace wc::sim {

struct VideoPlan {
  std::string video, subject, activity;
  int subject_index = 0;
  int frames = 0;
  uint64_t seed = 0;  // the video's own stream
};

struct SimPlan {
  std::vector<Subject> subjects;
  std::vector<Scene> scenes;  // one per subject
  std::vector<VideoPlan> videos;
};

// Validates the parameters and draws the plan. Deterministic for the seed.
bool PlanSimulation(const SimParams& params, uint64_t seed, SimPlan* plan, std::string* error);

// The ground-truth motion of one planned video.
std::vector<TruthFrame> SimulateTruth(const SimParams& params, const SimPlan& plan,
                                      const VideoPlan& video);

}  // namespace wc::sim
