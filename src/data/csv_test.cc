// Tests of the sequence CSV reader and writer against the spec
// (shared/spec/wristcompass-csv.md): round trips and every rejected input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>

#include "testing/scratch_dir.h"
#include "wristcompass/csv.h"
#include "wristcompass/sequence.h"

namespace wc {
namespace {

std::string TempPath(const std::string& name) { return test::ScratchPath(name + ".csv"); }

std::string WriteText(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Reads `text` and returns the error ("" on success).
std::string ReadError(const std::string& name, const std::string& text, Dataset* out = nullptr) {
  Dataset d;
  std::string error;
  const bool ok = ReadSequenceCsv(WriteText(name, text), &d, &error);
  if (out) *out = d;
  return ok ? "" : error;
}

const char* kWristHeader =
    "video,frame,time,subject,activity,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z,qw,qx,qy,qz\n";

Dataset RandomDataset(bool wrists_only, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Dataset d;
  d.wrists_only = wrists_only;
  d.extra_columns = {"note", "conf"};
  const char* notes[] = {"plain", "with, comma", "with \"quotes\"", "two\nlines", "", " padded "};
  for (int v = 0; v < 3; ++v) {
    Sequence s;
    s.video = v == 1 ? "vid,\"1\"" : "vid" + std::to_string(v);
    s.subject = v == 2 ? "" : "S" + std::to_string(v % 2);
    s.activity = v == 0 ? "pour, then stir" : "cut";
    int64_t index = 3;
    for (int i = 0; i < 25; ++i) {
      Frame f;
      f.index = index;
      index += 1 + (i % 4 == 0 ? 5 : 0);
      f.time = f.index / 30.0;
      for (Hand* h : {&f.right, &f.left}) {
        h->present = u(rng) > 0.2;
        for (int j = 0; j < kJointsPerHand; ++j) {
          if (h->present && (!wrists_only || j == 0))
            h->joints[j] = Vec3(n(rng), n(rng), 0.5 + n(rng));
          else
            h->joints[j].setConstant(NAN);
        }
      }
      if (u(rng) > 0.3) {
        Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
        f.world_R_cam = q.normalized().toRotationMatrix();
      }
      f.extras = {notes[i % 6], std::to_string(u(rng))};
      s.frames.push_back(f);
    }
    d.sequences.push_back(s);
  }
  return d;
}

void ExpectSameDataset(const Dataset& a, const Dataset& b) {
  ASSERT_EQ(a.sequences.size(), b.sequences.size());
  EXPECT_EQ(a.wrists_only, b.wrists_only);
  EXPECT_EQ(a.extra_columns, b.extra_columns);
  const int joints = a.wrists_only ? 1 : kJointsPerHand;
  for (size_t s = 0; s < a.sequences.size(); ++s) {
    const Sequence &x = a.sequences[s], &y = b.sequences[s];
    EXPECT_EQ(x.video, y.video);
    EXPECT_EQ(x.subject, y.subject);
    EXPECT_EQ(x.activity, y.activity);
    ASSERT_EQ(x.frames.size(), y.frames.size());
    for (size_t i = 0; i < x.frames.size(); ++i) {
      const Frame &f = x.frames[i], &g = y.frames[i];
      EXPECT_EQ(f.index, g.index);
      EXPECT_NEAR(f.time, g.time, 1e-9 * std::max(1.0, std::abs(f.time)));
      for (int h = 0; h < 2; ++h) {
        const Hand& p = h ? f.left : f.right;
        const Hand& q = h ? g.left : g.right;
        ASSERT_EQ(p.present, q.present) << s << " " << i << " " << h;
        for (int j = 0; j < kJointsPerHand; ++j) {
          if (p.present && j < joints) {
            EXPECT_LT((p.joints[j] - q.joints[j]).norm(), 1e-9);
          } else {
            EXPECT_TRUE(q.joints[j].array().isNaN().all());
          }
        }
      }
      ASSERT_EQ(f.world_R_cam.has_value(), g.world_R_cam.has_value());
      if (f.world_R_cam) {
        EXPECT_LT((*f.world_R_cam - *g.world_R_cam).norm(), 1e-9);
      }
      EXPECT_EQ(f.extras, g.extras);
    }
  }
}

// ---- Round trips ----------------------------------------------------------

TEST(Csv, RoundTripFullHands) {
  const Dataset d = RandomDataset(false, 1);
  const std::string path = TempPath("roundtrip_full");
  std::string error;
  ASSERT_TRUE(WriteSequenceCsv(path, d, &error)) << error;
  Dataset back;
  ASSERT_TRUE(ReadSequenceCsv(path, &back, &error)) << error;
  ExpectSameDataset(d, back);
  // Writing what was read gives the same bytes.
  const std::string path2 = TempPath("roundtrip_full2");
  ASSERT_TRUE(WriteSequenceCsv(path2, back, &error)) << error;
  EXPECT_EQ(Slurp(path), Slurp(path2));
}

TEST(Csv, RoundTripWristsOnly) {
  const Dataset d = RandomDataset(true, 2);
  const std::string path = TempPath("roundtrip_wrists");
  std::string error;
  ASSERT_TRUE(WriteSequenceCsv(path, d, &error)) << error;
  const std::string text = Slurp(path);
  EXPECT_EQ(text.find("r1_x"), std::string::npos);
  EXPECT_EQ(text.rfind("video,frame,time,subject,activity,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z,"
                       "qw,qx,qy,qz,note,conf\n",
                       0),
            0u);
  Dataset back;
  ASSERT_TRUE(ReadSequenceCsv(path, &back, &error)) << error;
  EXPECT_TRUE(back.wrists_only);
  ExpectSameDataset(d, back);
}

TEST(Csv, WriterColumnOrderAndOptions) {
  Dataset d = RandomDataset(false, 3);
  CsvWriteOptions opt;
  opt.write_ground_truth = false;
  opt.write_extras = false;
  std::vector<double> spread(d.NumFrames());
  for (size_t i = 0; i < spread.size(); ++i) spread[i] = i % 3 == 0 ? NAN : 0.5 * i;
  opt.appended = {{"spread_deg", spread}};
  const std::string path = TempPath("options");
  std::string error;
  ASSERT_TRUE(WriteSequenceCsv(path, d, opt, &error)) << error;
  const std::string text = Slurp(path);
  const std::string header = text.substr(0, text.find('\n'));
  EXPECT_EQ(header.find("qw"), std::string::npos);
  EXPECT_EQ(header.find("note"), std::string::npos);
  EXPECT_EQ(header.rfind("video,frame,time,subject,activity,r0_x,r0_y,r0_z,r1_x", 0), 0u);
  EXPECT_NE(header.find("r20_z,l0_x,l0_y,l0_z,l1_x"), std::string::npos);
  EXPECT_EQ(header.substr(header.size() - 17), ",l20_z,spread_deg");
  Dataset back;
  ASSERT_TRUE(ReadSequenceCsv(path, &back, &error)) << error;
  ASSERT_EQ(back.extra_columns, std::vector<std::string>{"spread_deg"});
  size_t row = 0;
  for (const Sequence& s : back.sequences) {
    for (const Frame& f : s.frames) {
      EXPECT_FALSE(f.world_R_cam.has_value());
      if (row % 3 == 0) {
        EXPECT_EQ(f.extras[0], "");
      } else {
        EXPECT_NEAR(std::stod(f.extras[0]), 0.5 * row, 1e-9);
      }
      ++row;
    }
  }
  // A wrong number of appended values, or a clashing name, is refused.
  opt.appended = {{"spread_deg", std::vector<double>(3, 1.0)}};
  EXPECT_FALSE(WriteSequenceCsv(path, d, opt, &error));
  EXPECT_NE(error.find("spread_deg"), std::string::npos) << error;
  opt.appended = {{"time", spread}};
  EXPECT_FALSE(WriteSequenceCsv(path, d, opt, &error));
  EXPECT_NE(error.find("'time'"), std::string::npos) << error;
}

TEST(Csv, WriterPrecisionAndNumberFormat) {
  Dataset d;
  Sequence s;
  s.video = "v";
  Frame f;
  f.index = 7;
  f.time = 1234.567890123;
  f.right.present = true;
  f.left.present = true;
  for (int j = 0; j < kJointsPerHand; ++j) {
    f.right.joints[j] = Vec3(0.123456789012345, -1e-7 * (j + 1), 3.0e-12);
    f.left.joints[j] = Vec3(-0.98765432109876, 2.5, 1.0 / 3.0);
  }
  s.frames.push_back(f);
  d.sequences.push_back(s);
  const std::string path = TempPath("precision");
  std::string error;
  ASSERT_TRUE(WriteSequenceCsv(path, d, &error)) << error;
  Dataset back;
  ASSERT_TRUE(ReadSequenceCsv(path, &back, &error)) << error;
  const Frame& g = back.sequences[0].frames[0];
  EXPECT_NEAR(g.time, f.time, 1e-9 * f.time);
  for (int j = 0; j < kJointsPerHand; ++j) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(g.right.joints[j][a], f.right.joints[j][a],
                  1e-9 * std::abs(f.right.joints[j][a]));
      EXPECT_NEAR(g.left.joints[j][a], f.left.joints[j][a], 1e-9 * std::abs(f.left.joints[j][a]));
    }
  }
  // Ground truth absent: empty qw..qz fields.
  const std::string text = Slurp(path);
  EXPECT_EQ(text.substr(text.size() - 5), ",,,,\n");
}

TEST(Csv, WriterRefusesInvalidDatasetsAndFailsAtomically) {
  Dataset d = RandomDataset(false, 4);
  const std::string path = TempPath("invalid");
  std::string error;
  std::ofstream(path, std::ios::binary) << "previous";
  Frame& f = d.sequences[0].frames[2];
  f.right.present = true;
  f.right.joints[4].x() = NAN;
  EXPECT_FALSE(WriteSequenceCsv(path, d, &error));
  EXPECT_NE(error.find("frame " + std::to_string(f.index)), std::string::npos) << error;
  EXPECT_NE(error.find("right hand joint 4"), std::string::npos) << error;
  EXPECT_EQ(Slurp(path), "previous");  // untouched
  EXPECT_FALSE(WriteSequenceCsv(TempPath("no/such/dir/x"), RandomDataset(false, 5), &error));
  EXPECT_NE(error.find("cannot create"), std::string::npos) << error;
}

// ---- Layout ---------------------------------------------------------------

TEST(Csv, ColumnsInAnyOrder) {
  const Dataset d = RandomDataset(false, 6);
  const std::string path = TempPath("ordered");
  std::string error;
  CsvWriteOptions opt;
  opt.write_extras = false;  // keep the fields free of quotes for the split below
  Dataset plain = d;
  plain.extra_columns.clear();
  for (Sequence& s : plain.sequences) {
    s.video = "v" + std::to_string(&s - plain.sequences.data());
    s.activity = "act";
    for (Frame& f : s.frames) f.extras.clear();
  }
  ASSERT_TRUE(WriteSequenceCsv(path, plain, opt, &error)) << error;
  // Permute every line's fields with one random permutation.
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(Slurp(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) fields.push_back(f);
    if (line.back() == ',') fields.push_back("");
    rows.push_back(fields);
  }
  std::vector<size_t> perm(rows[0].size());
  for (size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(7));
  std::string text;
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), perm.size());
    for (size_t i = 0; i < perm.size(); ++i) text += (i ? "," : "") + r[perm[i]];
    text += "\n";
  }
  EXPECT_NE(text.substr(0, 6), "video,");
  Dataset back;
  EXPECT_EQ(ReadError("permuted", text, &back), "");
  ExpectSameDataset(plain, back);
}

TEST(Csv, NonContiguousVideosKeepOrderOfFirstAppearance) {
  const std::string text = std::string(kWristHeader) +
                           "b,1,0.0,S1,,1,2,3,4,5,6,,,,\n"
                           "a,5,0.1,S2,,1,2,3,4,5,6,,,,\n"
                           "b,2,0.1,S1,,1,2,3,4,5,6,,,,\n"
                           "a,9,0.2,S2,,1,2,3,4,5,6,,,,\n"
                           "b,4,0.2,S1,,1,2,3,4,5,6,,,,\n";
  Dataset d;
  ASSERT_EQ(ReadError("noncontig", text, &d), "");
  ASSERT_EQ(d.sequences.size(), 2u);
  EXPECT_EQ(d.sequences[0].video, "b");
  EXPECT_EQ(d.sequences[1].video, "a");
  ASSERT_EQ(d.sequences[0].frames.size(), 3u);
  EXPECT_EQ(d.sequences[0].frames[2].index, 4);
  EXPECT_EQ(d.sequences[1].frames[1].index, 9);
  EXPECT_EQ(d.NumFrames(), 5u);
  EXPECT_EQ(d.Find("a"), 1);
  EXPECT_EQ(d.Find("c"), -1);
  EXPECT_TRUE(d.wrists_only);
}

TEST(Csv, MissingHandsAndGroundTruth) {
  const std::string text = std::string(kWristHeader) +
                           "v,0,0.0,,,0.1,0.2,0.3,,,,1,0,0,0\n"
                           "v,1,0.1,,,nan,NaN,nan,-0.1,0.2,0.5,,,,\n"
                           "v,2,0.2,,,1,2,3,4,5,6,0.5,0.5,0.5,0.5\n"
                           "v,3,0.3,,,1,2,3,4,5,6,1.0005,0,0,0\n";
  Dataset d;
  ASSERT_EQ(ReadError("missing", text, &d), "");
  const auto& f = d.sequences[0].frames;
  EXPECT_TRUE(f[0].right.present);
  EXPECT_FALSE(f[0].left.present);
  EXPECT_TRUE(f[0].left.wrist().array().isNaN().all());
  EXPECT_FALSE(f[1].right.present);
  EXPECT_TRUE(f[1].left.present);
  EXPECT_EQ(f[1].left.wrist(), Vec3(-0.1, 0.2, 0.5));
  EXPECT_TRUE(f[0].world_R_cam.has_value());
  EXPECT_FALSE(f[1].world_R_cam.has_value());
  // (0.5,0.5,0.5,0.5): 120 degrees about (1,1,1), maps x to y.
  EXPECT_LT((*f[2].world_R_cam * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-12);
  // Near-unit input is normalised.
  EXPECT_LT((*f[3].world_R_cam - Mat3::Identity()).norm(), 1e-12);
  EXPECT_EQ(d.sequences[0].subject, "");
}

// Hand's invariant: every joint nobody set is NaN, so a hand that is absent,
// or a joint a wrists-only file does not carry, never reads as a position.
TEST(Csv, UnsetJointsAreNaNByConstruction) {
  const Hand fresh;
  EXPECT_FALSE(fresh.present);
  for (const Vec3& j : fresh.joints) EXPECT_TRUE(j.array().isNaN().all());
  Dataset d;
  ASSERT_EQ(
      ReadError("nan_joints", std::string(kWristHeader) + "v,0,0.0,,,0.1,0.2,0.3,,,,,,,\n", &d),
      "");
  const Frame& f = d.sequences[0].frames[0];
  ASSERT_TRUE(f.right.present);
  for (int j = 1; j < kJointsPerHand; ++j)
    EXPECT_TRUE(f.right.joints[j].array().isNaN().all()) << "joint " << j;
  for (const Vec3& j : f.left.joints) EXPECT_TRUE(j.array().isNaN().all());
}

TEST(Csv, FullHandsWithoutGroundTruthColumns) {
  Dataset d = RandomDataset(false, 8);
  CsvWriteOptions opt;
  opt.write_ground_truth = false;
  const std::string path = TempPath("nogt");
  std::string error;
  ASSERT_TRUE(WriteSequenceCsv(path, d, opt, &error)) << error;
  Dataset back;
  ASSERT_TRUE(ReadSequenceCsv(path, &back, &error)) << error;
  EXPECT_FALSE(back.wrists_only);
  for (const Frame& f : back.sequences[0].frames) EXPECT_FALSE(f.world_R_cam.has_value());
}

TEST(Csv, RotationsOnlyFileIsAPredictionFile) {
  // `run -o` writes video,frame,time,qw,qx,qy,qz: eval must read it as it is.
  Dataset d;
  ASSERT_EQ(ReadError("rot",
                      "video,frame,time,qw,qx,qy,qz\n\"a, b\",0,0,1,0,0,0\n"
                      "\"a, b\",1,0.03,0.7071068,0.7071068,0,0\n\"a, b\",2,0.06,,,,\n",
                      &d),
            "");
  ASSERT_EQ(d.sequences.size(), 1u);
  EXPECT_EQ(d.sequences[0].video, "a, b");
  EXPECT_TRUE(d.wrists_only);
  ASSERT_EQ(d.sequences[0].frames.size(), 3u);
  for (const Frame& f : d.sequences[0].frames) {
    EXPECT_FALSE(f.right.present);
    EXPECT_FALSE(f.left.present);
  }
  ASSERT_TRUE(d.sequences[0].frames[1].world_R_cam);
  EXPECT_NEAR(GeodesicDistanceDeg(*d.sequences[0].frames[1].world_R_cam, Mat3::Identity()), 90,
              1e-4);
  EXPECT_FALSE(d.sequences[0].frames[2].world_R_cam);
  // Without rotations, hand columns are still required.
  EXPECT_NE(ReadError("none", "video,frame,time\nv,0,0\n", &d).find("column 'r0_x': missing"),
            std::string::npos);
}

TEST(Csv, NoVideoColumnMeansOneVideoNamedAfterTheFile) {
  Dataset d;
  ASSERT_EQ(
      ReadError("single",
                "frame,time,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z\n0,0,1,2,3,4,5,6\n1,0.1,1,2,3,,,\n", &d),
      "");
  ASSERT_EQ(d.sequences.size(), 1u);
  EXPECT_EQ(d.sequences[0].video, "single");
  EXPECT_EQ(d.sequences[0].frames.size(), 2u);
}

TEST(Csv, UnknownColumnsAreKeptVerbatim) {
  const std::string text =
      "conf,video,frame,time,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z,note\n"
      "0.9,v,0,0,1,2,3,4,5,6,\"a, \"\"b\"\"\"\n"
      " x ,v,1,0.1,1,2,3,4,5,6,\n";
  Dataset d;
  ASSERT_EQ(ReadError("extras", text, &d), "");
  EXPECT_EQ(d.extra_columns, (std::vector<std::string>{"conf", "note"}));
  EXPECT_EQ(d.sequences[0].frames[0].extras, (std::vector<std::string>{"0.9", "a, \"b\""}));
  EXPECT_EQ(d.sequences[0].frames[1].extras, (std::vector<std::string>{" x ", ""}));
}

TEST(Csv, QuotedFieldsBomCrlfAndBlankLines) {
  const std::string text =
      "\xEF\xBB\xBFvideo,frame,time,subject,activity,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z\r\n"
      "\"v,1\",0,0,\"S \"\"one\"\"\",\"two\r\nlines\",1,2,3,4,5,6\r\n"
      "\r\n"
      "\"v,1\",\"1\",0.1,\"S \"\"one\"\"\",\"two\r\nlines\",1,2,3,4,5,6\r\n"
      "\"v,1\",2,0.2,\"S \"\"one\"\"\",\"two\r\nlines\",1,2,3,4,5,x\r\n";
  Dataset d;
  const std::string err = ReadError("quoted", text, &d);
  // The bad row starts on physical line 7 (a quoted field spans two lines).
  EXPECT_NE(err.find(":7: column 'l0_z': not a number: 'x'"), std::string::npos) << err;
  const std::string good = text.substr(0, text.rfind("\"v,1\",2"));
  ASSERT_EQ(ReadError("quoted_good", good, &d), "");
  ASSERT_EQ(d.sequences.size(), 1u);
  EXPECT_EQ(d.sequences[0].video, "v,1");
  EXPECT_EQ(d.sequences[0].subject, "S \"one\"");
  EXPECT_EQ(d.sequences[0].activity, "two\r\nlines");
  EXPECT_EQ(d.sequences[0].frames.size(), 2u);
}

TEST(Csv, ActivityMayChangeWithinAVideoAndRoundTrips) {
  // EPIC-style: one label per action segment of a long video.
  const std::string text =
      "video,frame,time,subject,activity,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z\n"
      "v,0,0,S1,wash/sponge/plate,1,2,3,4,5,6\n"
      "v,1,0.1,S1,read/hand/recipe,1,2,3,4,5,6\n"
      "v,2,0.2,S1,,1,2,3,4,5,6\n"
      "v,3,0.3,S1,wash/sponge/plate,1,2,3,4,5,6\n";
  Dataset d;
  ASSERT_EQ(ReadError("activities", text, &d), "");
  const Sequence& s = d.sequences.at(0);
  EXPECT_EQ(s.activity, "wash/sponge/plate");
  const std::vector<std::string> want = {"wash/sponge/plate", "read/hand/recipe", "",
                                         "wash/sponge/plate"};
  for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(s.ActivityOf(s.frames[i]), want[i]) << i;
  const std::string path = TempPath("activities_back");
  std::string error;
  ASSERT_TRUE(WriteSequenceCsv(path, d, &error)) << error;
  Dataset back;
  ASSERT_TRUE(ReadSequenceCsv(path, &back, &error)) << error;
  for (size_t i = 0; i < want.size(); ++i)
    EXPECT_EQ(back.sequences[0].ActivityOf(back.sequences[0].frames[i]), want[i]) << i;
}

TEST(Csv, IntegralFloatFrameIndexIsAccepted) {
  Dataset d;
  ASSERT_EQ(ReadError("floatframe", std::string(kWristHeader) + "v,12.0,0,,,1,2,3,4,5,6,,,,\n", &d),
            "");
  EXPECT_EQ(d.sequences[0].frames[0].index, 12);
}

// ---- Rejected inputs: each names file, line and column --------------------

struct BadCase {
  const char* name;
  std::string text;
  std::string expected;  // after "<path>"
};

TEST(Csv, RejectsBadInputNamingLineAndColumn) {
  const std::string h = kWristHeader;
  const std::string ok1 = "v,0,0.0,S1,a,1,2,3,4,5,6,1,0,0,0\n";
  const std::vector<BadCase> cases = {
      {"nonnumber", h + ok1 + "v,1,0.1,S1,a,1,abc,3,4,5,6,1,0,0,0\n",
       ":3: column 'r0_y': not a number: 'abc'"},
      {"infinity", h + ok1 + "v,1,0.1,S1,a,1,2,3,inf,5,6,1,0,0,0\n",
       ":3: column 'l0_x': not finite: 'inf'"},
      {"neginf", h + "v,0,0.0,S1,a,1,2,3,4,5,-Infinity,1,0,0,0\n", ":2: column 'l0_z': not finite"},
      {"overflow", h + "v,0,0.0,S1,a,1,2,1e999,4,5,6,1,0,0,0\n", ":2: column 'r0_z': out of range"},
      {"badtime", h + ok1 + "v,1,soon,S1,a,1,2,3,4,5,6,1,0,0,0\n",
       ":3: column 'time': not a number: 'soon'"},
      {"inftime", h + ok1 + "v,1,inf,S1,a,1,2,3,4,5,6,1,0,0,0\n", ":3: column 'time': not finite"},
      {"emptytime", h + ok1 + "v,1,,S1,a,1,2,3,4,5,6,1,0,0,0\n", ":3: column 'time': empty"},
      {"nantime", h + ok1 + "v,1,nan,S1,a,1,2,3,4,5,6,1,0,0,0\n",
       ":3: column 'time': empty or nan"},
      {"emptyframe", h + ok1 + "v,,0.1,S1,a,1,2,3,4,5,6,1,0,0,0\n", ":3: column 'frame': empty"},
      {"fracframe", h + "v,1.5,0.1,S1,a,1,2,3,4,5,6,1,0,0,0\n",
       ":2: column 'frame': not an integer: '1.5'"},
      {"dupframe", h + ok1 + "w,0,0,S1,a,1,2,3,4,5,6,,,,\n" + "v,0,0.1,S1,a,1,2,3,4,5,6,1,0,0,0\n",
       ":4: column 'frame': frame 0 of video 'v' repeats frame 0 on line 2"},
      {"decframe", h + "v,5,0.0,S1,a,1,2,3,4,5,6,1,0,0,0\nv,3,0.1,S1,a,1,2,3,4,5,6,1,0,0,0\n",
       ":3: column 'frame': frame 3 of video 'v' decreases from frame 5 on line 2"},
      {"subject", h + ok1 + "w,0,0,S9,a,1,2,3,4,5,6,,,,\n" + "v,1,0.1,S2,a,1,2,3,4,5,6,1,0,0,0\n",
       ":4: column 'subject': 'S2' differs from 'S1' given for video 'v' on line 2"},
      {"subjectempty", h + ok1 + "v,1,0.1,,a,1,2,3,4,5,6,1,0,0,0\n",
       ":3: column 'subject': '' differs from 'S1'"},
      {"partialhand", h + ok1 + "v,1,0.1,S1,a,1,,3,4,5,6,1,0,0,0\n",
       ":3: column 'r0_y': right hand partially given: empty here but column 'r0_x' has a value"},
      {"partialleft", h + ok1 + "v,1,0.1,S1,a,1,2,3,nan,nan,6,1,0,0,0\n",
       ":3: column 'l0_x': left hand partially given: empty here but column 'l0_z' has a value"},
      {"partialgt", h + ok1 + "v,1,0.1,S1,a,1,2,3,4,5,6,1,0,,0\n",
       ":3: column 'qy': ground truth partially given"},
      {"zeroquat", h + ok1 + "v,1,0.1,S1,a,1,2,3,4,5,6,0,0,0,0\n",
       ":3: column 'qw': quaternion (qw,qx,qy,qz) = (0, 0, 0, 0) has norm 0, not 1 within 1e-3"},
      {"nonunitquat", h + ok1 + "v,1,0.1,S1,a,1,2,3,4,5,6,0.9,0,0,0.1\n",
       ":3: column 'qw': quaternion (qw,qx,qy,qz) = (0.9, 0, 0, 0.1) has norm 0.905539"},
      {"badquat", h + ok1 + "v,1,0.1,S1,a,1,2,3,4,5,6,1,0,zero,0\n",
       ":3: column 'qy': not a number: 'zero'"},
      {"emptyvideo", h + ok1 + ",1,0.1,S1,a,1,2,3,4,5,6,1,0,0,0\n",
       ":3: column 'video': empty video id"},
      {"fewfields", h + ok1 + "v,1,0.1,S1,a,1,2,3,4,5,6,1,0\n",
       ":3: column 'qy': missing: the row has 13 fields, the header 15"},
      {"manyfields", h + ok1 + "v,1,0.1,S1,a,1,2,3,4,5,6,1,0,0,0,9\n",
       ":3: the row has 16 fields, the header 15"},
      {"unterminated", h + ok1 + "\"v,1,0.1,S1,a,1,2,3,4,5,6,1,0,0,0\n",
       ":3: unterminated quoted field"},
      {"afterquote", h + ok1 + "\"v\"x,1,0.1,S1,a,1,2,3,4,5,6,1,0,0,0\n",
       ":3: text after the closing quote"},
      {"notime", "video,frame,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z\nv,0,1,2,3,4,5,6\n",
       ":1: column 'time': missing from the header"},
      {"noframe", "video,time,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z\nv,0,1,2,3,4,5,6\n",
       ":1: column 'frame': missing from the header"},
      {"nowrist", "video,frame,time,r0_x,r0_z,l0_x,l0_y,l0_z\nv,0,0,1,3,4,5,6\n",
       ":1: column 'r0_y': missing from the header"},
      {"fingers", "video,frame,time,r0_x,r0_y,r0_z,r1_x,l0_x,l0_y,l0_z\nv,0,0,1,2,3,1,4,5,6\n",
       ":1: column 'r1_y': missing from the header (a file with finger joints needs all 126"},
      {"halfquat",
       "video,frame,time,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z,qw,qx,qy\nv,0,0,1,2,3,4,5,6,1,0,0\n",
       ":1: column 'qz': missing from the header (ground truth needs all of qw,qx,qy,qz)"},
      {"dupcolumn", "video,frame,time,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z,time\nv,0,0,1,2,3,4,5,6,0\n",
       ":1: column 'time': appears twice in the header"},
      {"norows", h, ": no frames"},
      {"norows_blank", h + "\n\n", ": no frames"},
      {"empty", "", ": empty file"},
  };
  for (const BadCase& c : cases) {
    Dataset d;
    d.sequences.resize(1);  // a failed read leaves the output untouched
    const std::string path = WriteText(std::string("bad_") + c.name, c.text);
    std::string error;
    EXPECT_FALSE(ReadSequenceCsv(path, &d, &error)) << c.name;
    EXPECT_EQ(error.rfind(path + c.expected, 0), 0u)
        << c.name << "\n  got:      " << error << "\n  expected: " << path << c.expected;
    EXPECT_EQ(error.find('\n'), std::string::npos) << c.name;
    EXPECT_EQ(d.sequences.size(), 1u) << c.name;
  }
}

TEST(Csv, MissingFileIsAnError) {
  Dataset d;
  std::string error;
  EXPECT_FALSE(ReadSequenceCsv("/nonexistent/x.csv", &d, &error));
  EXPECT_NE(error.find("/nonexistent/x.csv: cannot open"), std::string::npos) << error;
}

TEST(Csv, PartialFingerJointIsAnError) {
  // A full-hand file: one empty finger coordinate of an otherwise given hand.
  Dataset d = RandomDataset(false, 9);
  d.sequences[0].activity = "act";  // no quoted commas before the joints
  Frame& f = d.sequences[0].frames[0];
  f.left.present = true;
  for (Vec3& j : f.left.joints) j = Vec3(0.1, 0.2, 0.3);
  const std::string path = TempPath("finger");
  std::string error;
  ASSERT_TRUE(WriteSequenceCsv(path, d, &error)) << error;
  std::string text = Slurp(path);
  const size_t line2 = text.find('\n') + 1;
  // Blank the 17th joint column of the left hand (l5_y): header position 5 + 63 + 16.
  size_t pos = line2;
  for (int i = 0; i < 5 + 63 + 16; ++i) pos = text.find(',', pos) + 1;
  const size_t end = text.find(',', pos);
  text.erase(pos, end - pos);
  Dataset back;
  const std::string err = ReadError("finger_bad", text, &back);
  EXPECT_NE(err.find(":2: column 'l5_y': left hand partially given"), std::string::npos) << err;
}

// ---- Invariants -----------------------------------------------------------

TEST(Dataset, IsValidCatchesBrokenInvariants) {
  const Dataset good = RandomDataset(false, 10);
  std::string error;
  EXPECT_TRUE(good.IsValid(&error)) << error;
  EXPECT_FALSE(Dataset().IsValid(&error));
  {
    Dataset d = good;
    d.sequences[1].video = d.sequences[0].video;
    EXPECT_FALSE(d.IsValid(&error));
    EXPECT_NE(error.find("appears twice"), std::string::npos);
  }
  {
    Dataset d = good;
    d.sequences[1].frames.clear();
    EXPECT_FALSE(d.IsValid(&error));
    EXPECT_NE(error.find("no frames"), std::string::npos);
  }
  {
    Dataset d = good;
    d.sequences[0].frames[3].index = d.sequences[0].frames[2].index;
    EXPECT_FALSE(d.IsValid(&error));
    EXPECT_NE(error.find("increase"), std::string::npos);
  }
  {
    Dataset d = good;
    d.sequences[0].frames[3].world_R_cam = 1.1 * Mat3::Identity();
    EXPECT_FALSE(d.IsValid(&error));
    EXPECT_NE(error.find("not a rotation"), std::string::npos);
    d.sequences[0].frames[3].world_R_cam = -Mat3::Identity();  // a reflection
    EXPECT_FALSE(d.IsValid(&error));
  }
  {
    Dataset d = good;
    d.sequences[0].frames[3].time = NAN;
    EXPECT_FALSE(d.IsValid(&error));
  }
  {
    Dataset d = good;
    d.sequences[2].frames[0].extras.pop_back();
    EXPECT_FALSE(d.IsValid(&error));
    EXPECT_NE(error.find("extra"), std::string::npos);
  }
  {
    // Wrists-only data need finite wrists only.
    Dataset d = RandomDataset(true, 11);
    EXPECT_TRUE(d.IsValid(&error)) << error;
    d.wrists_only = false;
    bool any_present = false;
    for (const Frame& f : d.sequences[0].frames) any_present |= f.right.present;
    ASSERT_TRUE(any_present);
    EXPECT_FALSE(d.IsValid(&error));
  }
}

TEST(Dataset, AppendRefusesASharedVideoAndMergesWristsOnly) {
  Dataset a, b;
  a.sequences.resize(1);
  a.sequences[0].video = "real";
  b.sequences.resize(2);
  b.sequences[0].video = "sim1";
  b.sequences[1].video = "sim2";
  b.wrists_only = true;
  std::string error;
  ASSERT_TRUE(AppendDataset(b, &a, &error)) << error;
  EXPECT_EQ(a.sequences.size(), 3u);
  EXPECT_EQ(a.sequences[2].video, "sim2");
  EXPECT_TRUE(a.wrists_only);
  EXPECT_FALSE(AppendDataset(b, &a, &error));
  EXPECT_EQ(error, "video 'sim1' is in both datasets");
  EXPECT_EQ(a.sequences.size(), 3u);
}

TEST(Dataset, SubsetCopiesSelectedSequences) {
  const Dataset d = RandomDataset(true, 12);
  const Dataset s = Subset(d, {2, 0});
  ASSERT_EQ(s.sequences.size(), 2u);
  EXPECT_EQ(s.sequences[0].video, d.sequences[2].video);
  EXPECT_EQ(s.sequences[1].video, d.sequences[0].video);
  EXPECT_EQ(s.sequences[0].frames.size(), d.sequences[2].frames.size());
  EXPECT_TRUE(s.wrists_only);
  EXPECT_EQ(s.extra_columns, d.extra_columns);
}

// ---- Speed ----------------------------------------------------------------

// A big file round-trips whole. Its speed is printed, not asserted: a timed
// unit test fails on a loaded or sanitized build, and speed claims belong in
// benchmarks.
TEST(Csv, RoundTripsThirtyMegabytes) {
  Dataset d;
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int v = 0; v < 10; ++v) {
    Sequence s;
    s.video = "video_" + std::to_string(v);
    s.subject = "S" + std::to_string(v % 3);
    for (int i = 0; i < 2000; ++i) {
      Frame f;
      f.index = i;
      f.time = i / 30.0;
      f.right.present = f.left.present = true;
      for (int j = 0; j < kJointsPerHand; ++j) {
        f.right.joints[j] = Vec3(u(rng), u(rng), u(rng));
        f.left.joints[j] = Vec3(u(rng), u(rng), u(rng));
      }
      f.world_R_cam =
          Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
      s.frames.push_back(f);
    }
    d.sequences.push_back(s);
  }
  // WC_KEEP_BIG_CSV: the file is kept, outside the scratch folder.
  const bool keep = std::getenv("WC_KEEP_BIG_CSV");
  const std::string path = keep ? testing::TempDir() + "wc_csv_big.csv" : TempPath("big");
  std::string error;
  // CPU time, not wall time: the test machine may be busy.
  const std::clock_t c0 = std::clock();
  ASSERT_TRUE(WriteSequenceCsv(path, d, &error)) << error;
  const std::clock_t c1 = std::clock();
  Dataset back;
  ASSERT_TRUE(ReadSequenceCsv(path, &back, &error)) << error;
  const std::clock_t c2 = std::clock();
  const double mb = Slurp(path).size() / 1e6;
  const double write_s = double(c1 - c0) / CLOCKS_PER_SEC;
  const double read_s = double(c2 - c1) / CLOCKS_PER_SEC;
  std::printf("  %.1f MB, %zu frames: write %.3f s, read %.3f s (CPU)\n", mb, back.NumFrames(),
              write_s, read_s);
  EXPECT_GT(mb, 30.0);
  EXPECT_EQ(back.NumFrames(), 20000u);
  ASSERT_EQ(back.sequences.size(), d.sequences.size());
  EXPECT_EQ(back.sequences[9].video, "video_9");
  EXPECT_LT(
      (back.sequences[9].frames[1999].left.joints[20] - d.sequences[9].frames[1999].left.joints[20])
          .norm(),
      1e-6);
  if (!keep) std::remove(path.c_str());
}

}  // namespace
}  // namespace wc
