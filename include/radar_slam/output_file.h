// Writing outputs without destroying inputs. The tools refuse an output path
// that is one of their inputs (the same file by device and inode, so through
// a symlink or a hard link as well), and write each output under a temporary
// name in the same directory, renamed over the final name only once complete:
// a failed or interrupted run leaves the previous file (or none) behind.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace radar_slam {

// Throws std::runtime_error "OUTPUT: is the same file as the input INPUT
// (refusing to overwrite it)" when `output` exists and is one of `inputs`.
// Inputs that do not exist are ignored here (their readers report them).
void refuseOutputOverInput(const std::string& output, const std::vector<std::string>& inputs);

// Throws std::runtime_error "--B: PATH is also the --A output" when two of the (option, path) outputs
// are one file: the same path, or the same existing file. Empty paths (outputs not asked for) are skipped.
void refuseSharedOutputs(const std::vector<std::pair<std::string, std::string>>& outputs);

// True when both paths name the same existing file.
bool sameFile(const std::string& a, const std::string& b);

class AtomicOutput {
 public:
  // `final_path`'s directory must exist; the temporary is
  // DIR/.NAME.PID.part, removed again unless commit() succeeds.
  explicit AtomicOutput(const std::string& final_path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::string& tempPath() const { return temp_; }
  const std::string& finalPath() const { return final_; }
  // Renames the temporary over the final path; throws naming it on failure.
  void commit();

 private:
  std::string final_, temp_;
  bool committed_ = false;
};

}  // namespace radar_slam
