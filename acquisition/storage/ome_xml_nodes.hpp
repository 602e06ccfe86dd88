#pragma once
// Walking an OME-XML document with pugixml: elements matched by their name
// without a namespace prefix, so "ome:Pixels" and "Pixels" both work.

#include <pugixml.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ome_xml.hpp"

namespace pinhole::acquisition::detail {

inline std::string_view local_name(const char* name) {
  std::string_view n(name);
  const auto colon = n.find(':');
  return colon == std::string_view::npos ? n : n.substr(colon + 1);
}

inline pugi::xml_node child(pugi::xml_node node, std::string_view name) {
  for (auto c : node.children())
    if (c.type() == pugi::node_element && local_name(c.name()) == name) return c;
  return {};
}

template <typename F>
void for_each_child(pugi::xml_node node, std::string_view name, F&& f) {
  for (auto c : node.children())
    if (c.type() == pugi::node_element && local_name(c.name()) == name) f(c);
}

[[noreturn]] inline void bad(const std::string& what) {
  throw std::runtime_error("OME-XML: " + what);
}

// What the channels of `image` (an Image element of the document `ome`) say
// beyond their names: ParsedOme::channel_measurement and ::channel_optics,
// size_c entries each. Throws (bad()) when a Channel refers to more than one
// measurement-settings annotation; optics it cannot read are noted instead.
void parse_channel_metadata(pugi::xml_node ome, pugi::xml_node image, ParsedOme& out);

}  // namespace pinhole::acquisition::detail
