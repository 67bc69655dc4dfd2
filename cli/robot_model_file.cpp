#include "cli/robot_model_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "io/error.hpp"
#include "io/robot/mjcf_reader.hpp"
#include "io/robot/urdf_reader.hpp"

namespace declash::cli {

io::RobotModel load_robot_model(const std::string& file) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error))
    throw io::Error(io::ErrorKind::missing_input, file + ": no such robot description (--model)");
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  bool urdf = ext == ".urdf";
  if (ext != ".urdf" && ext != ".mjcf") {
    // by the root element: <robot> is URDF, <mujoco> MJCF
    std::ifstream in(file);
    std::string head(4096, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    urdf = head.find("<robot") != std::string::npos && head.find("<mujoco") == std::string::npos;
  }
  return urdf ? io::read_urdf(file) : io::read_mjcf(file);
}

}  // namespace declash::cli
