// The data model's operations on whole datasets: the join of tracks with
// ground truth.
#include <gtest/gtest.h>

#include "wristcompass/geometry.h"
#include "wristcompass/sequence.h"

namespace wc {
namespace {

TEST(JoinGroundTruth, MatchesVideoAndFrameAndClearsOthers) {
  Dataset tracks, truth;
  tracks.sequences.resize(2);
  tracks.sequences[0].video = "a";
  tracks.sequences[1].video = "b";
  for (int i = 0; i < 4; ++i) {
    Frame f;
    f.index = i * 2;
    f.world_R_cam = Mat3::Identity();  // stale: must be replaced or cleared
    tracks.sequences[0].frames.push_back(f);
    tracks.sequences[1].frames.push_back(f);
  }
  truth.sequences.resize(2);
  truth.sequences[0].video = "a";
  truth.sequences[1].video = "c";
  truth.sequences[0].subject = "P01";  // a dataset's labels name the participant
  truth.sequences[0].activity = "stir";
  tracks.sequences[1].subject = "mine";
  const Mat3 R = ExpSO3(Vec3(0.1, 0.2, 0.3));
  for (int64_t index : {2, 3, 6}) {
    Frame f;
    f.index = index;
    f.world_R_cam = R;
    truth.sequences[0].frames.push_back(f);
    truth.sequences[1].frames.push_back(f);
  }
  int unmatched = 0;
  EXPECT_EQ(JoinGroundTruth(truth, &tracks, &unmatched), 2);
  EXPECT_EQ(unmatched, 1);
  const auto& a = tracks.sequences[0].frames;
  EXPECT_FALSE(a[0].world_R_cam);
  ASSERT_TRUE(a[1].world_R_cam);
  EXPECT_LT(GeodesicDistanceDeg(*a[1].world_R_cam, R), 1e-12);
  EXPECT_FALSE(a[2].world_R_cam);
  ASSERT_TRUE(a[3].world_R_cam);
  // The tracks take the labels' subject and activity where they have none.
  EXPECT_EQ(tracks.sequences[0].subject, "P01");
  EXPECT_EQ(tracks.sequences[0].activity, "stir");
  EXPECT_EQ(tracks.sequences[1].subject, "mine");
  // Video b has no labels: its stale rotations are gone too.
  for (const Frame& f : tracks.sequences[1].frames) EXPECT_FALSE(f.world_R_cam);
}

}  // namespace
}  // namespace wc
