// Tests of the frame- and video-level splits (stratified by subject,
// deterministic) and of subject-level folds (a partition of the subjects).
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "wristcompass/sequence.h"
#include "wristcompass/splits.h"

namespace wc {
namespace {

// Sequences: (subject, frames). Empty subject = its own subject.
Dataset MakeDataset(const std::vector<std::pair<std::string, int>>& spec) {
  Dataset d;
  for (size_t i = 0; i < spec.size(); ++i) {
    Sequence s;
    s.video = "v" + std::to_string(i);
    s.subject = spec[i].first;
    for (int f = 0; f < spec[i].second; ++f) {
      Frame fr;
      fr.index = f;
      fr.time = f / 30.0;
      s.frames.push_back(fr);
    }
    d.sequences.push_back(s);
  }
  return d;
}

std::vector<FrameRef> AllFrames(const Dataset& d) {
  std::vector<FrameRef> refs;
  for (size_t s = 0; s < d.sequences.size(); ++s)
    for (size_t f = 0; f < d.sequences[s].frames.size(); ++f)
      refs.push_back({static_cast<int>(s), static_cast<int>(f)});
  return refs;
}

bool Same(const std::vector<FrameRef>& a, const std::vector<FrameRef>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].sequence != b[i].sequence || a[i].frame != b[i].frame) return false;
  return true;
}

int64_t Key(const FrameRef& r) { return (int64_t{r.sequence} << 32) | r.frame; }

TEST(FrameLevelSplit, StratifiedBySubjectAndAPartition) {
  // S1 has 3 videos (300 frames), S2 one of 55, S3 two of 120 in total.
  const Dataset d =
      MakeDataset({{"S1", 100}, {"S2", 55}, {"S1", 150}, {"S3", 60}, {"S1", 50}, {"S3", 60}});
  const std::vector<FrameRef> cand = AllFrames(d);
  std::vector<FrameRef> train, val;
  FrameLevelSplit(cand, d, 0.2, 42, &train, &val);
  EXPECT_EQ(train.size() + val.size(), cand.size());
  std::map<std::string, int> val_per_subject, total_per_subject;
  std::set<int64_t> seen;
  for (const FrameRef& r : val) {
    ++val_per_subject[d.sequences[r.sequence].subject];
    EXPECT_TRUE(seen.insert(Key(r)).second);
  }
  for (const FrameRef& r : train) EXPECT_TRUE(seen.insert(Key(r)).second);
  EXPECT_EQ(seen.size(), cand.size());
  for (const FrameRef& r : cand) ++total_per_subject[d.sequences[r.sequence].subject];
  EXPECT_EQ(val_per_subject["S1"], 60);  // round(0.2 * 300)
  EXPECT_EQ(val_per_subject["S2"], 11);  // round(0.2 * 55)
  EXPECT_EQ(val_per_subject["S3"], 24);
  // Both sides keep the candidates' order.
  for (const auto* side : {&train, &val})
    for (size_t i = 1; i < side->size(); ++i) EXPECT_LT(Key((*side)[i - 1]), Key((*side)[i]));
  // Windows of one video fall on both sides (frame level, not video level).
  std::set<int> val_videos, train_videos;
  for (const FrameRef& r : val) val_videos.insert(r.sequence);
  for (const FrameRef& r : train) train_videos.insert(r.sequence);
  EXPECT_EQ(val_videos.size(), d.sequences.size());
  EXPECT_EQ(train_videos.size(), d.sequences.size());
}

TEST(VideoLevelSplit, WholeVideosPerSubjectAndAlwaysATrainingVideo) {
  // S1: 5 videos, S2: 1 video, S3: 2 videos; only every other frame is a candidate.
  const Dataset d = MakeDataset({{"S1", 10},
                                 {"S2", 12},
                                 {"S1", 14},
                                 {"S3", 16},
                                 {"S1", 18},
                                 {"S1", 20},
                                 {"S3", 22},
                                 {"S1", 24}});
  std::vector<FrameRef> cand;
  for (const FrameRef& r : AllFrames(d))
    if (r.frame % 2 == 0) cand.push_back(r);
  std::vector<FrameRef> train, val;
  VideoLevelSplit(cand, d, 0.4, 3, &train, &val);
  EXPECT_EQ(train.size() + val.size(), cand.size());
  std::map<int, int> side;  // video -> 0 train, 1 val; a video is on one side only
  for (const FrameRef& r : train) EXPECT_NE(side.emplace(r.sequence, 0).first->second, 1);
  for (const FrameRef& r : val) EXPECT_NE(side.emplace(r.sequence, 1).first->second, 0);
  for (const FrameRef& r : val) EXPECT_EQ(r.frame % 2, 0);  // only candidates
  std::map<std::string, int> val_videos;
  for (const auto& [video, is_val] : side) val_videos[d.sequences[video].subject] += is_val;
  EXPECT_EQ(val_videos["S1"], 2);  // round(0.4 * 5)
  EXPECT_EQ(val_videos["S2"], 0);  // its only video trains
  EXPECT_EQ(val_videos["S3"], 1);  // round(0.8), and one is left to train on
  for (const auto* part : {&train, &val})
    for (size_t i = 1; i < part->size(); ++i) EXPECT_LT(Key((*part)[i - 1]), Key((*part)[i]));
  std::vector<FrameRef> train2, val2, train3, val3;
  VideoLevelSplit(cand, d, 0.4, 3, &train2, &val2);
  EXPECT_TRUE(Same(val, val2));
  bool differs = false;
  for (uint64_t seed = 4; seed < 12 && !differs; ++seed) {
    VideoLevelSplit(cand, d, 0.4, seed, &train3, &val3);
    differs = !Same(val, val3);
  }
  EXPECT_TRUE(differs);
}

TEST(FrameLevelSplit, DeterministicForASeed) {
  const Dataset d = MakeDataset({{"A", 80}, {"B", 90}, {"", 40}});
  const std::vector<FrameRef> cand = AllFrames(d);
  std::vector<FrameRef> t1, v1, t2, v2, t3, v3;
  FrameLevelSplit(cand, d, 0.25, 7, &t1, &v1);
  FrameLevelSplit(cand, d, 0.25, 7, &t2, &v2);
  FrameLevelSplit(cand, d, 0.25, 8, &t3, &v3);
  EXPECT_TRUE(Same(t1, t2));
  EXPECT_TRUE(Same(v1, v2));
  EXPECT_FALSE(Same(v1, v3));
  EXPECT_EQ(v1.size(), v3.size());
  // Pinned values: the split must not change across platforms or standard
  // libraries (mt19937_64 is specified exactly; the shuffle is our own).
  ASSERT_GE(v1.size(), 3u);
  EXPECT_EQ(v1[0].sequence, 0);
  EXPECT_EQ(v1[0].frame, 0);
  EXPECT_EQ(v1[1].frame, 8);
  EXPECT_EQ(v1[2].frame, 10);
}

TEST(FrameLevelSplit, OneSubjectsSplitDoesNotDependOnOthers) {
  const Dataset d1 = MakeDataset({{"A", 100}});
  const Dataset d2 = MakeDataset({{"A", 100}, {"B", 70}});
  std::vector<FrameRef> t1, v1, t2, v2;
  FrameLevelSplit(AllFrames(d1), d1, 0.2, 3, &t1, &v1);
  FrameLevelSplit(AllFrames(d2), d2, 0.2, 3, &t2, &v2);
  std::vector<FrameRef> v2_a;
  for (const FrameRef& r : v2)
    if (r.sequence == 0) v2_a.push_back(r);
  EXPECT_TRUE(Same(v1, v2_a));
}

TEST(FrameLevelSplit, EveryFrameIsEquallyLikelyToBeHeldOut) {
  const Dataset d = MakeDataset({{"A", 10}});
  const std::vector<FrameRef> cand = AllFrames(d);
  std::vector<int> count(10, 0);
  const int trials = 4000;
  for (int seed = 0; seed < trials; ++seed) {
    std::vector<FrameRef> t, v;
    FrameLevelSplit(cand, d, 0.3, seed, &t, &v);
    ASSERT_EQ(v.size(), 3u);
    for (const FrameRef& r : v) ++count[r.frame];
  }
  for (int c : count) EXPECT_NEAR(c / double(trials), 0.3, 0.03);
}

TEST(FrameLevelSplit, ExtremeFractionsAndSubsetsOfCandidates) {
  const Dataset d = MakeDataset({{"A", 20}, {"B", 30}});
  std::vector<FrameRef> cand = AllFrames(d);
  std::vector<FrameRef> t, v;
  FrameLevelSplit(cand, d, 0.0, 1, &t, &v);
  EXPECT_TRUE(v.empty());
  EXPECT_EQ(t.size(), 50u);
  FrameLevelSplit(cand, d, 1.0, 1, &t, &v);
  EXPECT_TRUE(t.empty());
  EXPECT_EQ(v.size(), 50u);
  // Only the candidates are split (e.g. frames with both wrists).
  cand.erase(cand.begin() + 5, cand.begin() + 15);
  FrameLevelSplit(cand, d, 0.5, 1, &t, &v);
  EXPECT_EQ(t.size() + v.size(), 40u);
  for (const FrameRef& r : v) EXPECT_FALSE(r.sequence == 0 && r.frame >= 5 && r.frame < 15);
  EXPECT_EQ(v.size(), 5u + 15u);
}

TEST(SubjectFolds, PartitionTheSubjects) {
  // 7 subjects (S0..S4 plus two sequences with no subject), 12 sequences.
  const Dataset d = MakeDataset({{"S0", 5},
                                 {"S1", 5},
                                 {"S2", 5},
                                 {"S0", 5},
                                 {"S3", 5},
                                 {"S4", 5},
                                 {"", 5},
                                 {"S1", 5},
                                 {"", 5},
                                 {"S2", 5},
                                 {"S3", 5},
                                 {"S0", 5}});
  const auto folds = SubjectFolds(d, 3, 11);
  ASSERT_EQ(folds.size(), 3u);
  std::map<int, int> fold_of_sequence;
  std::map<std::string, std::set<int>> folds_of_subject;
  for (int k = 0; k < 3; ++k) {
    for (int s : folds[k]) {
      EXPECT_TRUE(fold_of_sequence.emplace(s, k).second) << "sequence " << s << " in two folds";
      const std::string& subj = d.sequences[s].subject;
      folds_of_subject[subj.empty() ? d.sequences[s].video : subj].insert(k);
    }
  }
  EXPECT_EQ(fold_of_sequence.size(), d.sequences.size());
  EXPECT_EQ(folds_of_subject.size(), 7u);  // the two unlabelled videos are separate subjects
  for (const auto& [subject, ks] : folds_of_subject) EXPECT_EQ(ks.size(), 1u) << subject;
  // Subjects are dealt evenly: 7 subjects into 3 folds -> 3, 2, 2.
  std::map<int, int> subjects_per_fold;
  for (const auto& [subject, ks] : folds_of_subject) ++subjects_per_fold[*ks.begin()];
  std::multiset<int> sizes;
  for (const auto& [k, n] : subjects_per_fold) sizes.insert(n);
  EXPECT_EQ(sizes, (std::multiset<int>{2, 2, 3}));
}

TEST(SubjectFolds, DeterministicForASeed) {
  std::vector<std::pair<std::string, int>> spec;
  for (int i = 0; i < 17; ++i) spec.push_back({"S" + std::to_string(i), 3});
  const Dataset d = MakeDataset(spec);
  EXPECT_EQ(SubjectFolds(d, 5, 1), SubjectFolds(d, 5, 1));
  EXPECT_NE(SubjectFolds(d, 5, 1), SubjectFolds(d, 5, 2));
  // Independent of the order of the sequences in the dataset.
  Dataset reversed = d;
  std::reverse(reversed.sequences.begin(), reversed.sequences.end());
  auto a = SubjectFolds(d, 5, 1), b = SubjectFolds(reversed, 5, 1);
  for (int k = 0; k < 5; ++k) {
    std::set<std::string> sa, sb;
    for (int s : a[k]) sa.insert(d.sequences[s].subject);
    for (int s : b[k]) sb.insert(reversed.sequences[s].subject);
    EXPECT_EQ(sa, sb);
  }
  EXPECT_TRUE(SubjectFolds(d, 0, 1).empty());
}

TEST(SubjectsFromIdBlocks, ContiguousSortedBlocksOfNearEqualSize) {
  Dataset d;
  for (const char* id :
       {"clip-007", "clip-001", "clip-010", "clip-003", "clip-004", "clip-002", "clip-009"}) {
    Sequence s;
    s.video = id;
    s.subject = "old";
    d.sequences.push_back(s);
  }
  SubjectsFromIdBlocks(&d, 3);
  std::map<std::string, std::string> block;
  for (const Sequence& s : d.sequences) block[s.video] = s.subject;
  // Sorted: 001 002 003 004 007 009 010 -> ranks 0..6, block = 1 + rank*3/7.
  EXPECT_EQ(block["clip-001"], "block1");
  EXPECT_EQ(block["clip-002"], "block1");
  EXPECT_EQ(block["clip-003"], "block1");
  EXPECT_EQ(block["clip-004"], "block2");
  EXPECT_EQ(block["clip-007"], "block2");
  EXPECT_EQ(block["clip-009"], "block3");
  EXPECT_EQ(block["clip-010"], "block3");
}

}  // namespace
}  // namespace wc
