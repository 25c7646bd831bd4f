// The held-out-subject measurement of whether an ensemble's spread predicts
// its error (see report.h): split by subject, train, predict, evaluate, pair.
#include <algorithm>
#include <set>

#include "wristcompass/report.h"

namespace wc {

bool RunHeldOutSpread(const Dataset& data, const HeldOutSpreadParams& params,
                      HeldOutSpreadResult* r, std::string* error) {
  *r = HeldOutSpreadResult();
  if (params.train.ensemble < 2) {
    *error = "an ensemble of at least 2 members is needed for a spread (got " +
             std::to_string(params.train.ensemble) + ")";
    return false;
  }
  auto subject_of = [](const Sequence& s) { return s.subject.empty() ? s.video : s.subject; };
  std::set<std::string> subjects;
  for (const Sequence& s : data.sequences) subjects.insert(subject_of(s));
  const int n = static_cast<int>(subjects.size());
  if (params.test_subjects < 1 || params.test_subjects >= n) {
    *error = "cannot hold out " + std::to_string(params.test_subjects) + " of " +
             std::to_string(n) + " subjects (need at least one on each side)";
    return false;
  }
  std::vector<std::string> sorted(subjects.begin(), subjects.end());
  r->train_subjects.assign(sorted.begin(), sorted.end() - params.test_subjects);
  r->test_subjects.assign(sorted.end() - params.test_subjects, sorted.end());
  std::vector<int> train_idx, test_idx;
  for (int i = 0; i < static_cast<int>(data.sequences.size()); ++i) {
    const std::string s = subject_of(data.sequences[i]);
    (std::binary_search(r->test_subjects.begin(), r->test_subjects.end(), s) ? test_idx : train_idx)
        .push_back(i);
  }
  const Dataset train = Subset(data, train_idx);
  r->test = Subset(data, test_idx);
  Model model;
  if (!Train(train, params.config, params.train, &model, &r->train, error)) return false;
  r->pred = PredictDataset(model, r->test, &r->spread_deg);
  if (!Evaluate(r->test, r->pred, &r->eval, error)) return false;
  std::vector<double> spread, err;
  PairSpreadWithError(r->eval, r->pred, r->spread_deg, &spread, &err);
  return MeasureSpreadError(spread, err, &r->stats, error);
}

}  // namespace wc
