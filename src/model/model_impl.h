// The inside of a wc::Model, shared by training, the model file and
// prediction: configuration, feature statistics and the members' weights.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <vector>

#include "model/weights.h"
#include "wristcompass/model.h"

namespace wc {

struct Model::Impl {
  ModelConfig config;
  FeatureStats stats;
  std::vector<Member> members;
  // Built from `members` by Prepare(): ready-to-run networks.
  std::vector<FusedGru> grus;
  std::vector<FusedMlp> mlps;

  // Builds the fused networks; false when the weights do not fit the config.
  bool Prepare(std::string* error);
  // Rotations (row-major 3x3, one row of 9 per window/frame) of member `m`
  // for the normalised feature matrix of one video. With `shift`, the input
  // of row t (its window, for the GRU) is reduced by shift.row(t) first.
  void RunMember(int m, const Eigen::MatrixXf& normalised, std::vector<Mat3>* rotations,
                 const Eigen::MatrixXf* shift = nullptr) const;
};

// The library's access to a Model's inside; null for a moved-from Model.
struct ModelInternals {
  static Model::Impl* Of(const Model& model) { return model.impl_.get(); }
};

// Every field of `config` that a model file keeps and a training depends on,
// as the model file's header writes it: equal JSON, equal training.
nlohmann::json ConfigJson(const ModelConfig& config);

// Number of scalar parameters of one member of `config` (for reports).
size_t CountParameters(const Member& member);

// The median geodesic distance (degrees) of an ensemble's members from their
// chordal mean `mean`; 0 for a single member.
double EnsembleSpreadDeg(const Mat3& mean, const std::vector<Mat3>& members);

}  // namespace wc
