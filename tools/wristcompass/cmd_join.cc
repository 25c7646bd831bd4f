// wristcompass join: hand tracks (extract) + rotation labels (label, or any
// CSV with qw..qz) -> one training / evaluation CSV.
#include <cstdio>

#include "command.h"
#include "wristcompass/csv.h"
#include "wristcompass/label.h"
#include "wristcompass/splits.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string tracks, truth, output;
  int id_blocks = 0;
};

int Run(const Opts& o) {
  std::string error;
  Dataset tracks, truth;
  if (!ReadSequenceCsv(o.tracks, &tracks, &error) || !ReadSequenceCsv(o.truth, &truth, &error))
    return Fail("join", error);
  int unmatched = 0;
  const int64_t labelled = JoinGroundTruth(truth, &tracks, &unmatched);
  if (labelled == 0)
    return Fail("join", o.truth + ": no frame matches a frame of " + o.tracks +
                            " (same video id and frame number)");
  if (o.id_blocks < 0) return Fail("join", "--id-blocks must be positive");
  if (o.id_blocks > 0) SubjectsFromIdBlocks(&tracks, o.id_blocks);
  if (!WriteSequenceCsv(o.output, tracks, &error)) return Fail("join", error);
  std::fprintf(stderr,
               "join: %lld of %zu frames labelled; %d labelled video(s) not in %s; wrote %s\n",
               static_cast<long long>(labelled), tracks.NumFrames(), unmatched, o.tracks.c_str(),
               o.output.c_str());
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Joins hand tracks (extract) and rotation labels (label) on video id and frame number: "
      "the tracks with qw..qz where a label exists");
  app->add_option("tracks", o->tracks, "WristCompass CSV of hand tracks")->required();
  app->add_option("truth", o->truth, "WristCompass CSV with world_R_cam (qw..qz)")->required();
  app->add_option("-o,--output", o->output, "output WristCompass CSV")->required();
  app->add_option("--id-blocks", o->id_blocks,
                  "set each video's subject to its block of contiguous (sorted) video ids, N "
                  "blocks: clips with neighbouring ids, likely one recording, stay together in "
                  "subject-level splits");
  return [o]() { return Run(*o); };
}

Registrar reg{{"join", Setup, 8}};

}  // namespace
}  // namespace wc::cli
