// A text file opened for reading, plain or gzip-compressed alike (zlib passes
// plain files through), as an std::istream. The bundled recordings keep their
// large text files (candump log, labels) as .gz.
#pragma once

#include <istream>
#include <memory>
#include <string>

namespace radar_slam {

class TextInput {
 public:
  explicit TextInput(const std::string& path);
  ~TextInput();
  TextInput(const TextInput&) = delete;
  TextInput& operator=(const TextInput&) = delete;

  bool ok() const;
  // Empty, or why reading stopped before the end (a truncated or corrupt
  // gzip stream): the stream then reports end of file at that point.
  const std::string& error() const;
  std::istream& stream() { return in_; }
  // Fraction of the file consumed so far (0..1).
  double fraction() const;

 private:
  class Buf;
  std::unique_ptr<Buf> buf_;
  std::istream in_;
};

}  // namespace radar_slam
