#include "scenarios/sumo_files.h"

#include <charconv>
#include <fstream>
#include <optional>
#include <sstream>

namespace autocast::scenarios {
namespace fs = std::filesystem;
namespace {

Expected<std::string> slurp(const fs::path& p, const std::string& what) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return Error{p.string() + ": cannot read " + what};
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// The text of `<tag ...>` (up to its closing '>'), outside comments; empty when absent.
std::string element(const std::string& xml, const std::string& tag) {
  std::size_t at = 0;
  while ((at = xml.find("<" + tag, at)) != std::string::npos) {
    const std::size_t open_comment = xml.rfind("<!--", at);
    const std::size_t close_comment = open_comment == std::string::npos ? std::string::npos : xml.find("-->", open_comment);
    if (open_comment != std::string::npos && (close_comment == std::string::npos || close_comment > at)) {
      at = close_comment == std::string::npos ? xml.size() : close_comment;  // inside a comment
      continue;
    }
    const char next = at + 1 + tag.size() < xml.size() ? xml[at + 1 + tag.size()] : '>';
    if (next != ' ' && next != '\t' && next != '\n' && next != '\r' && next != '/' && next != '>') {
      at += 1;
      continue;
    }
    const std::size_t end = xml.find('>', at);
    return xml.substr(at, end == std::string::npos ? std::string::npos : end - at + 1);
  }
  return "";
}

std::optional<std::string> attribute(const std::string& elem, const std::string& name) {
  for (const char q : {'"', '\''}) {
    const std::string key = name + "=" + q;
    std::size_t at = 0;
    while ((at = elem.find(key, at)) != std::string::npos) {
      const char before = at == 0 ? ' ' : elem[at - 1];
      if (before == ' ' || before == '\t' || before == '\n' || before == '\r') {
        const std::size_t from = at + key.size();
        const std::size_t to = elem.find(q, from);
        if (to == std::string::npos) return std::nullopt;
        return elem.substr(from, to - from);
      }
      at += key.size();
    }
  }
  return std::nullopt;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : s + ",") {
    if (c == ',' || c == ' ') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  return out;
}

bool numbers(const std::string& text, double* out, int n) {
  const std::vector<std::string> parts = split_list(text);
  if (static_cast<int>(parts.size()) != n) return false;
  for (int k = 0; k < n; ++k) {
    const std::string& p = parts[static_cast<std::size_t>(k)];
    auto [end, ec] = std::from_chars(p.data(), p.data() + p.size(), out[k]);
    if (ec != std::errc() || end != p.data() + p.size()) return false;
  }
  return true;
}

}  // namespace

Expected<SumoConfigFiles> read_sumocfg(const fs::path& sumocfg) {
  AC_ASSIGN_OR_RETURN(const std::string xml, slurp(sumocfg, "the SUMO configuration"));
  const fs::path dir = fs::absolute(sumocfg).parent_path();
  SumoConfigFiles files;
  // SUMO writes options as <net-file value="..."/>; a list is comma- (or space-) separated.
  const auto files_of = [&](const std::string& option) -> Expected<std::vector<fs::path>> {
    std::vector<fs::path> out;
    const std::string e = element(xml, option);
    if (e.empty()) return out;
    const auto v = attribute(e, "value");
    if (!v) return Error{sumocfg.string() + ": <" + option + "> has no value attribute"};
    for (const std::string& f : split_list(*v)) {
      const fs::path p = fs::path(f).is_absolute() ? fs::path(f) : dir / f;
      std::error_code ec;
      if (!fs::exists(p, ec)) return Error{sumocfg.string() + ": " + option + " '" + f + "' not found (" + p.lexically_normal().string() + ")"};
      out.push_back(p.lexically_normal());
    }
    return out;
  };
  AC_ASSIGN_OR_RETURN(const auto nets, files_of("net-file"));
  if (nets.size() != 1) return Error{sumocfg.string() + ": expected one net-file, found " + std::to_string(nets.size())};
  files.net = nets.front();
  AC_ASSIGN_OR_RETURN(files.routes, files_of("route-files"));
  AC_ASSIGN_OR_RETURN(files.additionals, files_of("additional-files"));
  return files;
}

Expected<NetLocation> read_net_location(const fs::path& net_file) {
  AC_ASSIGN_OR_RETURN(const std::string xml, slurp(net_file, "the SUMO network"));
  const std::string e = element(xml, "location");
  if (e.empty()) return Error{net_file.string() + ": no <location> element (not a SUMO network?)"};
  NetLocation loc;
  const auto get = [&](const char* name) -> Expected<std::string> {
    const auto v = attribute(e, name);
    if (!v) return Error{net_file.string() + ": <location> has no " + std::string(name)};
    return *v;
  };
  AC_ASSIGN_OR_RETURN(const std::string offset, get("netOffset"));
  double xy[2];
  if (!numbers(offset, xy, 2)) return Error{net_file.string() + ": <location netOffset='" + offset + "'>: expected x,y"};
  loc.offset_x_m = xy[0];
  loc.offset_y_m = xy[1];
  AC_ASSIGN_OR_RETURN(const std::string conv, get("convBoundary"));
  if (!numbers(conv, loc.conv, 4)) return Error{net_file.string() + ": <location convBoundary='" + conv + "'>: expected 4 numbers"};
  AC_ASSIGN_OR_RETURN(const std::string orig, get("origBoundary"));
  if (!numbers(orig, loc.orig, 4)) return Error{net_file.string() + ": <location origBoundary='" + orig + "'>: expected 4 numbers"};
  AC_ASSIGN_OR_RETURN(loc.proj, get("projParameter"));
  return loc;
}

Expected<std::vector<NetJunction>> read_net_junctions(const fs::path& net_file) {
  AC_ASSIGN_OR_RETURN(const std::string xml, slurp(net_file, "the SUMO network"));
  std::vector<NetJunction> out;
  // One pass: comments skipped as they come (the file may be large, an OpenStreetMap import).
  for (std::size_t at = 0; (at = xml.find('<', at)) != std::string::npos;) {
    if (xml.compare(at, 4, "<!--") == 0) {
      const std::size_t close = xml.find("-->", at);
      if (close == std::string::npos) break;
      at = close + 3;
      continue;
    }
    const std::size_t end = xml.find('>', at);
    if (end == std::string::npos) break;
    if (xml.compare(at, 10, "<junction ") == 0) {
      const std::string e = xml.substr(at, end - at + 1);
      const auto id = attribute(e, "id"), x = attribute(e, "x"), y = attribute(e, "y");
      double xy[2];
      if (!id || !x || !y || !numbers(*x + "," + *y, xy, 2))
        return Error{net_file.string() + ": a <junction> without id, x and y: " + e.substr(0, 120)};
      if (!id->empty() && (*id)[0] != ':') out.push_back({*id, attribute(e, "type").value_or(""), xy[0], xy[1]});
    }
    at = end + 1;
  }
  return out;
}

}  // namespace autocast::scenarios
