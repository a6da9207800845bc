#include "lamina/io/pvd_collection.hpp"

#include <cstdio>

namespace lamina {
namespace {

/// Escapes the characters that would end or break an XML attribute value.
std::string xml_attribute(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

void PvdCollection::add(double time, int layer, const std::string& file) {
  entries_.push_back({time, layer, file});
}

std::string PvdCollection::encode() const {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const Entry& e : entries_) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "    <DataSet timestep=\"%.9g\" group=\"\" part=\"%d\" file=\"",
                  e.time, e.layer);
    out += buf;
    out += xml_attribute(e.file) + "\"/>\n";
  }
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

}  // namespace lamina
