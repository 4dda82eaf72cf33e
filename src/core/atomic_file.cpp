#include "core/atomic_file.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "brickkit/errors.hpp"

namespace brickkit {

namespace {
std::string TempSibling(const std::string& path) {
  const std::filesystem::path p(path);
  // Keep the extension so that writers choosing a format by it (cv::imwrite) still can. The
  // name is appended to, not built as "." + ...: GCC 12 warned (-Wrestrict) on that operator+
  // inlined here, a false positive of its.
  std::string name = ".";
  name += p.stem().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  name += p.extension().string();
  return (p.parent_path() / name).string();
}
}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  PendingFile file(path);
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    ThrowUnless(static_cast<bool>(out), path + ": cannot open for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    ThrowUnless(static_cast<bool>(out), path + ": write failed");
  }
  file.Commit();
}

PendingFile::PendingFile(std::string path) : path_(std::move(path)), temp_(TempSibling(path_)) {}

PendingFile::~PendingFile() {
  if (!committed_) std::remove(temp_.c_str());
}

void PendingFile::Commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  ThrowUnless(!ec, path_ + ": cannot write (" + ec.message() + ")");
  committed_ = true;
}

}  // namespace brickkit
