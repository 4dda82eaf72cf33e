// Whole-or-absent output files: written to a temporary sibling, then renamed into place.
#pragma once

#include <string>

namespace brickkit {

// Writes bytes to path atomically; throws InputError naming the path if it cannot.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

// A temporary sibling of path for writers that need a file name (cv::imwrite); call Commit()
// to rename it into place. An uncommitted file is removed on destruction.
class PendingFile {
 public:
  explicit PendingFile(std::string path);
  ~PendingFile();
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;
  const std::string& temp_path() const { return temp_; }
  void Commit();

 private:
  std::string path_, temp_;
  bool committed_ = false;
};

}  // namespace brickkit
