#pragma once
// Progress on stderr: a bar with frame, steps/s and ETA on a terminal; one plain line per frame
// otherwise (farm logs); one JSON object per frame with --log-format json; only warnings with --quiet.
#include <string>

#include "pbf/run.hpp"

namespace pbf::app {

class Progress {
 public:
  Progress(bool quiet, bool json = false);
  void frame(const FrameReport& report);
  void note(const std::string& message);     ///< dropped by --quiet
  void warning(const std::string& message);  ///< printed even with --quiet
  void finish();

 private:
  bool quiet_;
  bool json_;
  bool terminal_;
  bool bar_open_ = false;
  void print(const std::string& message, const char* kind);
};

}  // namespace pbf::app
