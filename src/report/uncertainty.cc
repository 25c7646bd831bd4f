// Does an ensemble's spread mean something? Rank correlation of spread and
// aligned error per frame, and the error of the lowest / highest spread
// quartiles; plus reading the spread_deg column back from a prediction file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <numeric>

#include "wristcompass/eval.h"
#include "wristcompass/report.h"

namespace wc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

bool MeasureSpreadError(const std::vector<double>& spread_deg, const std::vector<double>& error_deg,
                        SpreadErrorStats* stats, std::string* error) {
  *stats = SpreadErrorStats();
  if (spread_deg.size() != error_deg.size()) {
    *error = "spread and error have different lengths (" + std::to_string(spread_deg.size()) +
             " vs " + std::to_string(error_deg.size()) + ")";
    return false;
  }
  std::vector<double> s, e;
  for (size_t i = 0; i < spread_deg.size(); ++i)
    if (std::isfinite(spread_deg[i]) && std::isfinite(error_deg[i])) {
      s.push_back(spread_deg[i]);
      e.push_back(error_deg[i]);
    }
  if (s.size() < 4) {
    *error =
        "only " + std::to_string(s.size()) + " frames have both a spread and an error (need 4)";
    return false;
  }
  stats->frames = static_cast<int>(s.size());
  stats->spearman = SpearmanRho(s, e);
  stats->spread_q1_deg = Quantile(s, 0.25);
  stats->spread_q3_deg = Quantile(s, 0.75);
  stats->median_spread_deg = Quantile(s, 0.5);
  stats->median_error_deg = Median(e);
  std::vector<double> low, high;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] <= stats->spread_q1_deg) low.push_back(e[i]);
    if (s[i] >= stats->spread_q3_deg) high.push_back(e[i]);
  }
  stats->low_frames = static_cast<int>(low.size());
  stats->high_frames = static_cast<int>(high.size());
  stats->low_median_error_deg = Median(low);
  stats->high_median_error_deg = Median(high);
  return true;
}

bool SpreadColumn(const Dataset& pred, std::vector<double>* spread, std::string* error) {
  spread->clear();
  const auto it = std::find(pred.extra_columns.begin(), pred.extra_columns.end(), "spread_deg");
  if (it == pred.extra_columns.end()) {
    *error = "no spread_deg column (predictions of a single model, not an ensemble)";
    return false;
  }
  const size_t col = it - pred.extra_columns.begin();
  for (const Sequence& s : pred.sequences)
    for (const Frame& f : s.frames) {
      const std::string& text = col < f.extras.size() ? f.extras[col] : std::string();
      if (text.empty() || text == "nan" || text == "NaN") {
        spread->push_back(kNaN);
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < 0) {
        *error = "video " + s.video + " frame " + std::to_string(f.index) + ": spread_deg '" +
                 text + "' is not a non-negative number";
        return false;
      }
      spread->push_back(v);
    }
  return true;
}

void PairSpreadWithError(const EvalReport& report, const Dataset& pred,
                         const std::vector<double>& spread, std::vector<double>* spread_out,
                         std::vector<double>* error_out) {
  spread_out->clear();
  error_out->clear();
  std::map<std::string, size_t> first;  // video -> dataset-order offset of its first frame
  size_t offset = 0;
  for (const Sequence& s : pred.sequences) {
    first[s.video] = offset;
    offset += s.frames.size();
  }
  for (const VideoEval& v : report.per_video) {
    const int p = pred.Find(v.video);
    if (p < 0) continue;
    const Sequence& seq = pred.sequences[p];
    std::map<int64_t, size_t> row;
    for (size_t i = 0; i < seq.frames.size(); ++i) row[seq.frames[i].index] = first[v.video] + i;
    for (size_t i = 0; i < v.frame_index.size() && i < v.error_deg.size(); ++i) {
      const auto it = row.find(v.frame_index[i]);
      if (it == row.end() || it->second >= spread.size()) continue;
      spread_out->push_back(spread[it->second]);
      error_out->push_back(v.error_deg[i]);
    }
  }
}

std::string SpreadErrorText(const SpreadErrorStats& s) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "ensemble spread vs aligned error over %d frames:\n"
                "  Spearman rank correlation          %+.3f\n"
                "  median spread                      %.2f deg (quartiles %.2f / %.2f)\n"
                "  median error, all frames           %.2f deg\n"
                "  median error, lowest spread  25%%   %.2f deg (%d frames, spread <= %.2f)\n"
                "  median error, highest spread 25%%   %.2f deg (%d frames, spread >= %.2f)\n",
                s.frames, s.spearman, s.median_spread_deg, s.spread_q1_deg, s.spread_q3_deg,
                s.median_error_deg, s.low_median_error_deg, s.low_frames, s.spread_q1_deg,
                s.high_median_error_deg, s.high_frames, s.spread_q3_deg);
  return buf;
}

}  // namespace wc
