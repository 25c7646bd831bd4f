// A batch plan folder: plan.json, manifest.jsonl and one video's record
// (what `batch task`, `status` and `merge` read back from a shared disk).
#include "batch/records.h"
#include "fuzz/fuzz_input.h"
#include "wristcompass/batch.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto paths =
      wc::fuzz::WriteFiles(data, size, {"plan.json", "manifest.jsonl", "records/000000.json"});
  wc::BatchPlan plan;
  std::string error;
  if (wc::ReadBatchPlan(wc::fuzz::ScratchDir(), &plan, &error)) plan.ShardFrames();
  wc::ReadRecord(paths[2]);
  return 0;
}
