#include "radar_slam/output_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <stdexcept>

namespace radar_slam {

bool sameFile(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void refuseOutputOverInput(const std::string& output, const std::vector<std::string>& inputs) {
  for (const auto& in : inputs)
    if (!in.empty() && sameFile(output, in))
      throw std::runtime_error(output + ": is the same file as the input " + in + " (refusing to overwrite it)");
}

namespace {
// One name per file, before it exists: the existing part of the path resolved (symlinks, "..") and the
// rest normalised ("./o//a" and "/abs/o/a" alike).
std::string outputKey(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  return ec ? std::filesystem::path(path).lexically_normal().string() : p.string();
}
}  // namespace

void refuseSharedOutputs(const std::vector<std::pair<std::string, std::string>>& outputs) {
  for (size_t b = 0; b < outputs.size(); ++b)
    for (size_t a = 0; a < b; ++a) {
      const std::string &pa = outputs[a].second, &pb = outputs[b].second;
      if (!pa.empty() && !pb.empty() && (outputKey(pa) == outputKey(pb) || sameFile(pa, pb)))
        throw std::runtime_error("--" + outputs[b].first + ": " + pb + " is also the --" + outputs[a].first + " output");
    }
}

AtomicOutput::AtomicOutput(const std::string& final_path) : final_(final_path) {
  const auto slash = final_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string() : final_.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? final_ : final_.substr(slash + 1);
  if (name.empty()) throw std::runtime_error(final_ + ": an output file name is needed");
  temp_ = dir + "." + name + "." + std::to_string(::getpid()) + ".part";
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicOutput::commit() {
  if (std::rename(temp_.c_str(), final_.c_str()) != 0)
    throw std::runtime_error(final_ + ": cannot write (" + std::strerror(errno) + ")");
  committed_ = true;
}

}  // namespace radar_slam
