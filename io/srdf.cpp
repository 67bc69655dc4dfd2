#include "io/srdf.hpp"

#include <pugixml.hpp>
#include <sstream>

#include "io/error.hpp"

namespace declash::io {

std::vector<SrdfPair> read_srdf(const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(path.c_str());
  if (parsed.status == pugi::status_file_not_found || parsed.status == pugi::status_io_error)
    throw Error(ErrorKind::missing_input, path + ": cannot open the SRDF file");
  if (!parsed)
    throw Error(ErrorKind::bad_data, path + ": not valid XML at byte " + std::to_string(parsed.offset) + ": " +
                                         parsed.description());
  const pugi::xml_node robot = doc.child("robot");
  if (!robot) throw Error(ErrorKind::bad_data, path + ": expected a <robot> element (SRDF)");
  std::vector<SrdfPair> out;
  std::size_t index = 0;
  for (const pugi::xml_node node : robot.children("disable_collisions")) {
    SrdfPair p{node.attribute("link1").value(), node.attribute("link2").value(), node.attribute("reason").value()};
    if (p.link1.empty() || p.link2.empty())
      throw Error(ErrorKind::bad_data, path + ": <disable_collisions> " + std::to_string(index) +
                                           ": needs link1 and link2 attributes");
    out.push_back(std::move(p));
    ++index;
  }
  return out;
}

std::string format_srdf(const std::string& robot_name, const std::vector<SrdfPair>& pairs) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  doc.append_child(pugi::node_comment).set_value(" pairs declash does not test (written by declash pairs); edit them and give the file back to check or repair ");
  pugi::xml_node robot = doc.append_child("robot");
  robot.append_attribute("name") = robot_name.c_str();
  for (const SrdfPair& p : pairs) {
    pugi::xml_node node = robot.append_child("disable_collisions");
    node.append_attribute("link1") = p.link1.c_str();
    node.append_attribute("link2") = p.link2.c_str();
    node.append_attribute("reason") = p.reason.c_str();
  }
  std::ostringstream out;
  doc.save(out, "  ");
  return out.str();
}

}  // namespace declash::io
