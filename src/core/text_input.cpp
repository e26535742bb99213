#include "radar_slam/text_input.h"

#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <streambuf>

namespace radar_slam {

class TextInput::Buf : public std::streambuf {
 public:
  explicit Buf(const std::string& path) : f_(gzopen(path.c_str(), "rb")) {
    if (f_) gzbuffer(f_, 1 << 16);
    struct stat sb;
    size_ = ::stat(path.c_str(), &sb) == 0 ? static_cast<double>(sb.st_size) : 0.0;
  }
  ~Buf() override {
    if (f_) gzclose(f_);
  }
  bool ok() const { return f_ != nullptr; }
  const std::string& error() const { return error_; }
  double fraction() const { return f_ && size_ > 0 ? std::min(1.0, static_cast<double>(gzoffset(f_)) / size_) : 0.0; }

 protected:
  int_type underflow() override {
    if (!f_) return traits_type::eof();
    if (!error_.empty()) return traits_type::eof();
    const int n = gzread(f_, data_, sizeof(data_));
    if (n <= 0) {
      // gzread returns 0 at the end and also for a truncated member (then
      // gzerror says Z_BUF_ERROR); a corrupt stream gives -1 (Z_DATA_ERROR).
      int code = Z_OK;
      const char* msg = gzerror(f_, &code);
      if (n < 0 || code != Z_OK) error_ = std::string("gzip: ") + (msg && *msg ? msg : "read error");
      return traits_type::eof();
    }
    setg(data_, data_, data_ + n);
    return traits_type::to_int_type(data_[0]);
  }

 private:
  gzFile f_;
  double size_ = 0.0;
  std::string error_;
  char data_[1 << 16];
};

TextInput::TextInput(const std::string& path) : buf_(std::make_unique<Buf>(path)), in_(buf_.get()) {
  if (!buf_->ok()) in_.setstate(std::ios::failbit);
}

TextInput::~TextInput() = default;

bool TextInput::ok() const { return buf_->ok(); }

const std::string& TextInput::error() const { return buf_->error(); }

double TextInput::fraction() const { return buf_->fraction(); }

}  // namespace radar_slam
