#include "radar_slam/can/candump_source.h"

#include <chrono>
#include <stdexcept>
#include <thread>

namespace radar_slam {
namespace can {

namespace {


double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

CandumpSource::CandumpSource(const CandumpSourceOptions& options)
    : options_(options),
      input_(std::make_unique<TextInput>(options.path)),
      reader_(std::make_unique<CandumpReader>(input_->stream())) {
  if (!input_->ok()) throw std::runtime_error(options.path + ": cannot open candump file");
  if (options_.rate <= 0.0) throw std::runtime_error("candump replay rate must be > 0");
  sleep_ = [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
  clock_ = steadyNow;
}

bool CandumpSource::rewind() {
  auto input = std::make_unique<TextInput>(options_.path);
  if (!input->ok()) {
    error_ = options_.path + ": cannot open candump file again";
    return false;
  }
  reader_.reset();
  input_ = std::move(input);
  reader_ = std::make_unique<CandumpReader>(input_->stream());
  started_ = false;
  return true;
}

FrameSource::Result CandumpSource::read(Received& out, double /*timeout_s*/) {
  const auto st = reader_->next(out);
  if (st == CandumpReader::Status::kEnd) {
    if (!input_->error().empty())
      throw std::runtime_error(options_.path + ":" + std::to_string(reader_->lineNumber()) + ": " + input_->error() +
                               " (the log is truncated or corrupt; " + std::to_string(frames_) + " frames read)");
    return Result::kEnd;
  }
  if (st == CandumpReader::Status::kBadLine) {
    ++bad_lines_;
    error_ = options_.path + ":" + std::to_string(reader_->lineNumber()) + ": " + reader_->error();
    return Result::kBadInput;
  }
  ++frames_;
  if (options_.realtime) {
    if (!started_ || out.stamp_us < log_t0_us_) {  // first frame, or the log went back in time
      started_ = true;
      log_t0_us_ = out.stamp_us;
      wall_t0_ = clock_();
    } else {
      const double due = wall_t0_ + static_cast<double>(out.stamp_us - log_t0_us_) * 1e-6 / options_.rate;
      const double wait = due - clock_();
      if (wait > 0.0) sleep_(wait);
    }
  }
  return Result::kFrame;
}

double CandumpSource::fractionRead() const { return input_->fraction(); }

std::map<std::string, uint64_t> CandumpSource::counters() const {
  return {{"frames", frames_}, {"bad_lines", bad_lines_}};
}

}  // namespace can
}  // namespace radar_slam
