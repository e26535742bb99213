#include "radar_slam/json.h"

#include <nlohmann/json.hpp>

namespace radar_slam {

std::string jsonString(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace radar_slam
