// Video in, overlay out: frames of a video file or an image folder, decoded
// ahead, and the overlay that draws the hands for a person to check.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wristcompass/camera.h"
#include "wristcompass/hand_tracker.h"

namespace wc {

// Frames of a video file (OpenCV videoio, FFmpeg) or of a folder of images
// (.jpg .jpeg .png .bmp .tif .tiff .webp), decoded ahead on a
// background thread. Frames that fail to decode are skipped and counted.
// A video's frames are numbered from 0 in stream order. An image's frame
// number is the number in its file name when every name in the folder has one
// and no two share it (EPIC-KITCHENS' frame_0000000001.jpg is frame 1, the
// number EPIC Fields' poses and WiLoR's outputs use; frames go in that order);
// otherwise its position in name order, from 0.
class FrameReader {
 public:
  struct Info {
    int width = 0, height = 0;  // of the first frame
    double fps = 0;             // video rate, or the rate given for images
    int64_t frame_count = -1;   // -1 when unknown
    bool is_video = false;
  };
  // `image_fps` sets the times of an image folder's frames.
  static std::unique_ptr<FrameReader> Open(const std::string& path, double image_fps,
                                           std::string* error);
  virtual ~FrameReader() = default;
  virtual const Info& info() const = 0;
  // The next good frame, its index in the source and its time (s); false at
  // the end. `image` stays valid until the next call.
  virtual bool Next(ImageView* image, int64_t* index, double* time) = 0;
  virtual int64_t skipped() const = 0;  // undecodable frames so far
  virtual std::string last_skip_reason() const = 0;
  virtual double decode_ms() const = 0;  // total decoding time so far
};

// The number of frames of a video (from the container's header: nothing is
// decoded) or of an image folder (its image files); -1 when the container
// does not say or the input cannot be opened.
int64_t ProbeFrameCount(const std::string& path);

// Draws the hands over frames for a person to check: a video (.mp4, .avi,
// .mkv, .mov) or, for any other path, a folder of numbered JPEG files.
class OverlayWriter {
 public:
  static std::unique_ptr<OverlayWriter> Open(const std::string& path, int width, int height,
                                             double fps, std::string* error);
  virtual ~OverlayWriter() = default;
  virtual bool Write(const ImageView& frame, int64_t index,
                     const std::vector<HandObservation>& hands, std::string* error) = 0;
  // Finishes the file (a video is written under a temporary name until then).
  virtual bool Close(std::string* error) = 0;
};

}  // namespace wc
