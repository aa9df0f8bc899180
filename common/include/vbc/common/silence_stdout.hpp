#pragma once
/// @file
/// Silences file descriptor 1 for a scope: some ViSP calls print to stdout (vpXmlParserCamera
/// announces every camera it reads, vpHandEyeCalibration::calibrate prints its working), which would corrupt JSON written to stdout.

namespace vbc::common {

class SilenceStdout {
 public:
  SilenceStdout();
  ~SilenceStdout();
  SilenceStdout(const SilenceStdout&) = delete;
  SilenceStdout& operator=(const SilenceStdout&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace vbc::common
