#include "io/robot/robot_reader.hpp"

#include <fstream>
#include <pugixml.hpp>
#include <sstream>

#include "io/error.hpp"
#include "io/robot/mjcf_reader.hpp"
#include "io/robot/urdf_reader.hpp"

namespace declash::io {

RobotModel read_robot(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::missing_input, path.string() + ": cannot open the robot description");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  // the root element's name; a malformed document goes to the URDF reader, which says where it breaks
  pugi::xml_document doc;
  (void)doc.load_buffer(text.data(), text.size());
  const std::string root = doc.document_element().name();
  if (root == "mujoco") return read_mjcf_text(std::move(text), path);
  if (root == "robot" || root.empty()) return read_urdf_text(std::move(text), path);
  throw Error(ErrorKind::bad_data, path.string() + ": <" + root + "> is neither a URDF <robot> nor an MJCF <mujoco>");
}

}  // namespace declash::io
