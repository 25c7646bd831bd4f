// Train/validation splits: the paper's frame-level split stratified by subject,
// and subject-level k-fold cross-validation. Deterministic for a seed.
#include <algorithm>
#include <map>
#include <random>

#include "wristcompass/sequence.h"
#include "wristcompass/splits.h"

namespace wc {
namespace {

// Unbiased integer in [0, n) from the raw generator output (no dependence on
// the standard library's distribution implementations).
uint64_t UniformBelow(std::mt19937_64& rng, uint64_t n) {
  const uint64_t threshold = (0 - n) % n;  // 2^64 mod n
  while (true) {
    const uint64_t r = rng();
    if (r >= threshold) return r % n;
  }
}

template <typename T>
void Shuffle(std::vector<T>* v, std::mt19937_64& rng) {
  for (size_t i = v->size(); i > 1; --i) std::swap((*v)[i - 1], (*v)[UniformBelow(rng, i)]);
}

uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A per-subject seed, so that one subject's split does not change when other
// subjects are added or removed.
uint64_t SubjectSeed(uint64_t seed, const std::string& subject) {
  uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a
  for (unsigned char c : subject) h = (h ^ c) * 0x100000001B3ull;
  return SplitMix64(seed ^ SplitMix64(h));
}

// The subject key of a sequence; an empty subject is its own subject.
std::string SubjectKey(const Sequence& s) {
  return s.subject.empty() ? std::string("\x01video:") + s.video : s.subject;
}

}  // namespace

void FrameLevelSplit(const std::vector<FrameRef>& candidates, const Dataset& data, double fraction,
                     uint64_t seed, std::vector<FrameRef>* train, std::vector<FrameRef>* val) {
  train->clear();
  val->clear();
  fraction = std::clamp(fraction, 0.0, 1.0);
  // Candidate positions per subject (std::map: a fixed order of subjects).
  std::map<std::string, std::vector<size_t>> by_subject;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const int s = candidates[i].sequence;
    if (s < 0 || s >= static_cast<int>(data.sequences.size())) continue;
    by_subject[SubjectKey(data.sequences[s])].push_back(i);
  }
  std::vector<char> is_val(candidates.size(), 0), used(candidates.size(), 0);
  for (auto& [subject, positions] : by_subject) {
    std::mt19937_64 rng(SubjectSeed(seed, subject));
    Shuffle(&positions, rng);
    const size_t n_val = static_cast<size_t>(std::llround(fraction * positions.size()));
    for (size_t k = 0; k < positions.size(); ++k) {
      used[positions[k]] = 1;
      is_val[positions[k]] = k < n_val;
    }
  }
  // Both sides keep the candidates' order.
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (!used[i]) continue;
    (is_val[i] ? val : train)->push_back(candidates[i]);
  }
}

void VideoLevelSplit(const std::vector<FrameRef>& candidates, const Dataset& data, double fraction,
                     uint64_t seed, std::vector<FrameRef>* train, std::vector<FrameRef>* val) {
  train->clear();
  val->clear();
  fraction = std::clamp(fraction, 0.0, 1.0);
  std::vector<char> has(data.sequences.size(), 0);
  for (const FrameRef& ref : candidates)
    if (ref.sequence >= 0 && ref.sequence < static_cast<int>(has.size())) has[ref.sequence] = 1;
  std::map<std::string, std::vector<int>> by_subject;  // videos with candidates
  for (size_t s = 0; s < has.size(); ++s)
    if (has[s]) by_subject[SubjectKey(data.sequences[s])].push_back(static_cast<int>(s));
  std::vector<char> is_val(data.sequences.size(), 0);
  for (auto& [subject, videos] : by_subject) {
    std::mt19937_64 rng(SubjectSeed(seed, subject));
    Shuffle(&videos, rng);
    const size_t n_val = std::min(static_cast<size_t>(std::llround(fraction * videos.size())),
                                  videos.size() - 1);  // a subject keeps a training video
    for (size_t k = 0; k < n_val; ++k) is_val[videos[k]] = 1;
  }
  for (const FrameRef& ref : candidates) {
    if (ref.sequence < 0 || ref.sequence >= static_cast<int>(has.size())) continue;
    (is_val[ref.sequence] ? val : train)->push_back(ref);
  }
}

std::vector<std::vector<int>> SubjectFolds(const Dataset& data, int k, uint64_t seed) {
  if (k < 1) return {};
  std::map<std::string, std::vector<int>> by_subject;
  for (size_t i = 0; i < data.sequences.size(); ++i)
    by_subject[SubjectKey(data.sequences[i])].push_back(static_cast<int>(i));
  std::vector<const std::vector<int>*> subjects;
  for (const auto& entry : by_subject) subjects.push_back(&entry.second);
  std::mt19937_64 rng(SplitMix64(seed));
  Shuffle(&subjects, rng);
  std::vector<std::vector<int>> folds(k);
  for (size_t i = 0; i < subjects.size(); ++i) {
    std::vector<int>& fold = folds[i % k];
    fold.insert(fold.end(), subjects[i]->begin(), subjects[i]->end());
  }
  for (std::vector<int>& fold : folds) std::sort(fold.begin(), fold.end());
  return folds;
}

void SubjectsFromIdBlocks(Dataset* data, int blocks) {
  const int n = static_cast<int>(data->sequences.size());
  if (n == 0 || blocks < 1) return;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return data->sequences[a].video < data->sequences[b].video; });
  blocks = std::min(blocks, n);
  for (int rank = 0; rank < n; ++rank)
    data->sequences[order[rank]].subject =
        "block" + std::to_string(1 + static_cast<int64_t>(rank) * blocks / n);
}

}  // namespace wc
