// --cameras tables: video,fx,fy,cx,cy,width,height per row; a table that reads
// is then looked up and size-checked as extract does for its inputs.
#include "fuzz/fuzz_input.h"
#include "wristcompass/camera_table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto paths = wc::fuzz::WriteFiles(data, size, {"cameras.csv"});
  wc::CameraTable table;
  std::string error;
  if (!wc::ReadCameraTable(paths[0], &table, &error)) return 0;
  const wc::CameraTableRow* row = nullptr;
  std::vector<std::string> inputs = {"clips/P01-7.mp4", "P01-7", "frames/", ""};
  if (!table.rows.empty()) inputs.push_back("clips/" + table.rows[0].video + ".mp4");
  for (const std::string& input : inputs) {
    if (table.Lookup(input, &row, &error)) table.CheckFrameSize(*row, 480, 480, &error);
  }
  return 0;
}
