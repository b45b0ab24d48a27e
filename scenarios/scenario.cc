#include "scenarios/scenario.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "scenarios/rsu_sites.h"
#include "scenarios/sumo_files.h"
#include "sim/core/check.h"
#include "sim/core/rng.h"

#ifndef AUTOCAST_SOURCE_DIR
#define AUTOCAST_SOURCE_DIR "."
#endif

namespace autocast::scenarios {
namespace fs = std::filesystem;
namespace {

// fs::exists without an error code throws (e.g. ENAMETOOLONG on a long --scenario or network value):
// an unusable path is a missing file here.
bool exists_nothrow(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

std::string where_of(const fs::path& file, const toml::node& node) {
  const auto& src = node.source();
  return file.string() + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
}

// Rejects keys a table does not know, so a typo in a scenario file is an error.
Status check_keys(const fs::path& file, const toml::table& t, const std::string& table_name,
                  const std::set<std::string>& known) {
  for (const auto& [k, v] : t) {
    if (!known.contains(std::string(k.str()))) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      return Error{where_of(file, v) + ": unknown key '" + std::string(k.str()) + "' in " + table_name +
                   " (expected one of: " + list + ")"};
    }
  }
  return ok_status();
}

template <class T>
Expected<T> required(const fs::path& file, const toml::table& t, const std::string& key, const std::string& table_name) {
  const toml::node* n = t.get(key);
  if (!n) return Error{file.string() + ": " + table_name + "." + key + " is missing"};
  if (auto v = n->value<T>()) return *v;
  return Error{where_of(file, *n) + ": " + table_name + "." + key + " has the wrong type"};
}

template <class T>
Expected<T> optional_value(const fs::path& file, const toml::table& t, const std::string& key,
                           const std::string& table_name, T fallback) {
  const toml::node* n = t.get(key);
  if (!n) return fallback;
  if (auto v = n->value<T>()) return *v;
  return Error{where_of(file, *n) + ": " + table_name + "." + key + " has the wrong type"};
}

Expected<std::vector<std::string>> string_list(const fs::path& file, const toml::table& t, const std::string& key,
                                               const std::string& table_name) {
  const toml::node* n = t.get(key);
  if (!n) return Error{file.string() + ": " + table_name + "." + key + " is missing"};
  const toml::array* a = n->as_array();
  if (!a || a->empty()) return Error{where_of(file, *n) + ": " + table_name + "." + key + ": expected a non-empty list of strings"};
  std::vector<std::string> out;
  for (const auto& e : *a) {
    auto s = e.value<std::string>();
    if (!s) return Error{where_of(file, e) + ": " + table_name + "." + key + ": expected strings"};
    out.push_back(*s);
  }
  return out;
}

Expected<Role> parse_role(const std::string& s, const std::string& where) {
  if (s == "ego") return Role::kEgo;
  if (s == "collider") return Role::kCollider;
  if (s == "occluder") return Role::kOccluder;
  if (s == "background") return Role::kBackground;
  return Error{where + ": role = '" + s + "': expected ego, collider, occluder or background"};
}

Expected<Placement> parse_placement(const std::string& s, const std::string& where) {
  if (s == "ego") return Placement::kEgo;
  if (s == "collider") return Placement::kCollider;
  if (s == "static") return Placement::kStatic;
  if (s == "behind") return Placement::kBehind;
  return Error{where + ": place = '" + s + "': expected ego, collider, static or behind"};
}

Status parse_file_params(const fs::path& file, const toml::table& t, Params& params) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    const std::string where = where_of(file, v);
    ParamValue value;
    if (auto b = v.value_exact<bool>()) value = *b;
    else if (auto i = v.value_exact<std::int64_t>()) value = *i;
    else if (auto d = v.value_exact<double>()) value = *d;
    else if (auto s = v.value_exact<std::string>()) value = *s;
    else return Error{where + ": params." + key + ": expected a boolean, number or string"};
    AC_TRY(params.set(key, value, where));
  }
  return ok_status();
}

Expected<Scenario> parse_scenario(const fs::path& file) {
  if (!exists_nothrow(file)) return Error{file.string() + ": scenario file not found"};
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    return Error{file.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                 std::to_string(e.source().begin.column) + ": TOML parse error: " + std::string(e.description())};
  }
  if (auto st = check_keys(file, root, "the scenario",
                           {"name", "nhtsa", "description", "network", "conflict", "params", "vtypes", "actors", "background"});
      !st)
    return st.error();

  Scenario sc;
  sc.file = fs::absolute(file);
  AC_ASSIGN_OR_RETURN(sc.name, required<std::string>(file, root, "name", "scenario"));
  auto nhtsa = optional_value<std::int64_t>(file, root, "nhtsa", "scenario", 0);
  if (!nhtsa) return nhtsa.error();
  sc.nhtsa_number = static_cast<int>(*nhtsa);
  AC_ASSIGN_OR_RETURN(sc.description, optional_value<std::string>(file, root, "description", "scenario", ""));

  auto net = required<std::string>(file, root, "network", "scenario");
  if (!net) return net.error();
  sc.network_prefix = (sc.file.parent_path() / *net).lexically_normal();
  for (const char* ext : {".nod.xml", ".edg.xml"}) {
    fs::path p = sc.network_prefix;
    p += ext;
    if (!exists_nothrow(p)) return Error{file.string() + ": network = '" + *net + "': missing SUMO file " + p.string()};
  }
  // What the run reads: this file and the plain XML that build_network gives netconvert.
  AC_ASSIGN_OR_RETURN(InputFile self, digest_file("scenario", file));
  sc.inputs.push_back(std::move(self));
  for (const char* ext : {"nod", "edg", "con", "tll"}) {
    fs::path p = sc.network_prefix;
    p += std::string(".") + ext + ".xml";
    if (!exists_nothrow(p)) continue;
    AC_ASSIGN_OR_RETURN(InputFile f, digest_file(ext, p));
    sc.inputs.push_back(std::move(f));
  }

  auto conflict = optional_value<std::string>(file, root, "conflict", "scenario", "crossing");
  if (!conflict) return conflict.error();
  if (*conflict == "crossing") sc.conflict = ConflictKind::kCrossing;
  else if (*conflict == "lane_entry") sc.conflict = ConflictKind::kLaneEntry;
  else if (*conflict == "abeam") sc.conflict = ConflictKind::kAbeam;
  else return Error{file.string() + ": conflict = '" + *conflict + "': expected crossing, lane_entry or abeam"};

  if (const toml::table* p = root["params"].as_table())
    if (auto st = parse_file_params(file, *p, sc.params); !st) return st.error();

  if (const toml::table* vt = root["vtypes"].as_table()) {
    for (const auto& [k, v] : *vt) {
      const toml::table* t = v.as_table();
      const std::string tname = "vtypes." + std::string(k.str());
      if (!t) return Error{where_of(file, v) + ": " + tname + ": expected a table"};
      if (auto st = check_keys(file, *t, tname, {"vclass", "length_m", "width_m", "height_m"}); !st) return st.error();
      VTypeSpec spec;
      spec.id = std::string(k.str());
      AC_ASSIGN_OR_RETURN(spec.sumo_vclass, optional_value<std::string>(file, *t, "vclass", tname, "passenger"));
      for (auto [key, dst] : {std::pair{"length_m", &spec.length_m}, {"width_m", &spec.width_m}, {"height_m", &spec.height_m}}) {
        auto x = optional_value<double>(file, *t, key, tname, *dst);
        if (!x) return x.error();
        if (!(*x > 0.0 && *x < 100.0))
          return Error{where_of(file, *t->get(key)) + ": " + tname + "." + key + " = " + std::to_string(*x) + ": expected a length in (0, 100) m"};
        *dst = *x;
      }
      sc.vtypes.push_back(spec);
    }
  }

  const toml::array* actors = root["actors"].as_array();
  if (!actors) return Error{file.string() + ": [[actors]] is missing"};
  for (const auto& node : *actors) {
    const toml::table* t = node.as_table();
    if (!t) return Error{where_of(file, node) + ": actors: expected tables"};
    const std::string tname = "actors";
    if (auto st = check_keys(file, *t, tname, {"id", "role", "vtype", "lanes", "place", "speed", "position_m", "overtake", "avoid", "keep_lane", "count", "gap_m", "lateral_m", "sync", "heading_deg", "past_end_m", "stream"}); !st)
      return st.error();
    const std::string where = where_of(file, node);
    ActorSpec a;
    AC_ASSIGN_OR_RETURN(a.id, required<std::string>(file, *t, "id", tname));
    auto role = required<std::string>(file, *t, "role", tname);
    if (!role) return role.error();
    AC_ASSIGN_OR_RETURN(a.role, parse_role(*role, where));
    AC_ASSIGN_OR_RETURN(a.vtype, required<std::string>(file, *t, "vtype", tname));
    if (!sc.find_vtype(a.vtype)) return Error{where + ": actor " + a.id + ": vtype = '" + a.vtype + "' is not defined under [vtypes]"};
    AC_ASSIGN_OR_RETURN(a.lanes, string_list(file, *t, "lanes", tname));
    auto place = required<std::string>(file, *t, "place", tname);
    if (!place) return place.error();
    AC_ASSIGN_OR_RETURN(a.placement, parse_placement(*place, where));
    AC_ASSIGN_OR_RETURN(a.speed_param, optional_value<std::string>(file, *t, "speed", tname, ""));
    if (a.placement != Placement::kStatic) {
      const ParamSpec* s = find_param(a.speed_param);
      if (!s || s->type != ParamType::kDouble)
        return Error{where + ": actor " + a.id + ": speed = '" + a.speed_param + "': expected the name of a speed parameter (e.g. ego_speed_kmh)"};
    }
    AC_ASSIGN_OR_RETURN(a.position_m, optional_value<double>(file, *t, "position_m", tname, 0.0));
    AC_ASSIGN_OR_RETURN(a.overtake, optional_value<std::string>(file, *t, "overtake", tname, ""));
    AC_ASSIGN_OR_RETURN(a.avoid, optional_value<bool>(file, *t, "avoid", tname, true));
    AC_ASSIGN_OR_RETURN(a.keep_lane, optional_value<bool>(file, *t, "keep_lane", tname, false));
    AC_ASSIGN_OR_RETURN(a.lateral_m, optional_value<double>(file, *t, "lateral_m", tname, 0.0));
    if (!std::isfinite(a.lateral_m) || std::abs(a.lateral_m) > 5.0 || (a.lateral_m != 0.0 && a.placement != Placement::kStatic))
      return Error{where + ": actor " + a.id + ": lateral_m = " + std::to_string(a.lateral_m) + ": expected -5..5 m, on a static actor"};
    AC_ASSIGN_OR_RETURN(a.sync, optional_value<std::string>(file, *t, "sync", tname, ""));
    if (!a.sync.empty() && (a.sync != "ego" || a.placement != Placement::kCollider))
      return Error{where + ": actor " + a.id + ": sync = '" + a.sync + "': expected \"ego\", on the actor with place = \"collider\""};
    AC_ASSIGN_OR_RETURN(a.heading_deg, optional_value<double>(file, *t, "heading_deg", tname, 0.0));
    if (!std::isfinite(a.heading_deg) || std::abs(a.heading_deg) > 90.0 || (a.heading_deg != 0.0 && a.placement != Placement::kStatic))
      return Error{where + ": actor " + a.id + ": heading_deg = " + std::to_string(a.heading_deg) + ": expected -90..90 degrees, on a static actor"};
    AC_ASSIGN_OR_RETURN(a.past_end_m, optional_value<double>(file, *t, "past_end_m", tname, -1.0));
    if (t->contains("past_end_m") && (!std::isfinite(a.past_end_m) || a.past_end_m < 0.0 || a.past_end_m > 50.0 ||
                                      a.placement != Placement::kStatic || t->contains("position_m")))
      return Error{where + ": actor " + a.id + ": past_end_m = " + std::to_string(a.past_end_m) +
                   ": expected 0..50 m, on a static actor without position_m"};
    auto count = optional_value<std::int64_t>(file, *t, "count", tname, 1);
    if (!count) return count.error();
    AC_ASSIGN_OR_RETURN(const std::string stream, optional_value<std::string>(file, *t, "stream", tname, "behind"));
    if ((stream != "behind" && stream != "source") || (t->contains("stream") && (a.placement != Placement::kCollider || *count < 2)))
      return Error{where + ": actor " + a.id + ": stream = '" + stream + "': expected \"behind\" or \"source\", on the collider with count > 1"};
    a.source = stream == "source";
    auto gap = optional_value<double>(file, *t, "gap_m", tname, 6.0);
    if (!gap) return gap.error();
    if (!std::isfinite(*gap) || *gap < 0.0 || *gap > 1000.0)
      return Error{where + ": actor " + a.id + ": gap_m = " + std::to_string(*gap) + ": expected 0..1000 m"};
    a.gap_m = *gap;
    if (*count < 1 || *count > 50) return Error{where + ": actor " + a.id + ": count = " + std::to_string(*count) + ": expected 1..50"};
    if (*count > 1 && a.past_end_m >= 0.0)
      return Error{where + ": actor " + a.id + ": past_end_m places one actor: expected count = 1"};
    if (*count > 1 && a.placement != Placement::kStatic && a.placement != Placement::kCollider)
      return Error{where + ": actor " + a.id + ": count > 1 needs place = \"static\" (a row) or \"collider\" (a stream)"};
    if (a.placement == Placement::kBehind && a.overtake.empty())
      return Error{where + ": actor " + a.id + ": place = \"behind\" needs overtake = the actor it starts behind"};
    // A row of parked vehicles or a stream behind the collider: ids occluder, occluder_2, ...; each one
    // vehicle length + gap further back.
    const double pitch = sc.find_vtype(a.vtype)->length_m + *gap;
    for (std::int64_t n = 0; n < *count; ++n) {
      ActorSpec copy = a;
      if (n > 0) copy.id = a.id + "_" + std::to_string(n + 1);
      if (a.placement == Placement::kStatic) copy.position_m = a.position_m - static_cast<double>(n) * pitch;
      if (a.placement == Placement::kCollider) copy.follower = static_cast<int>(n);
      if (n > 0) copy.sync.clear();  // followers keep their gap, not the ego's timing
      sc.actors.push_back(copy);
    }
  }
  std::set<std::string> ids;
  for (const auto& a : sc.actors)
    if (!ids.insert(a.id).second) return Error{file.string() + ": actor id '" + a.id + "' appears twice"};
  for (const auto& a : sc.actors)
    if (!a.overtake.empty() && !ids.contains(a.overtake))
      return Error{file.string() + ": actor " + a.id + ": overtake = '" + a.overtake + "' is not an actor"};
  if (!sc.find_actor("ego") || !sc.find_actor("collider"))
    return Error{file.string() + ": a scenario needs actors with ids 'ego' and 'collider'"};

  if (const toml::table* bg = root["background"].as_table()) {
    if (auto st = check_keys(file, *bg, "background", {"edges", "vtype", "routes"}); !st) return st.error();
    AC_ASSIGN_OR_RETURN(sc.background.edges, string_list(file, *bg, "edges", "background"));
    sc.background.routes = {sc.background.edges};
    if (bg->contains("routes")) {
      AC_ASSIGN_OR_RETURN(const auto routes, string_list(file, *bg, "routes", "background"));
      sc.background.routes.clear();
      for (const std::string& r : routes) {
        std::vector<std::string> edges;
        std::istringstream in(r);
        for (std::string e; in >> e;) edges.push_back(e);
        if (edges.empty()) return Error{file.string() + ": background.routes: an empty route; expected space-separated edge ids"};
        sc.background.routes.push_back(std::move(edges));
      }
    }
    auto vt = required<std::string>(file, *bg, "vtype", "background");
    if (!vt) return vt.error();
    if (!sc.find_vtype(*vt)) return Error{file.string() + ": background.vtype = '" + *vt + "' is not defined under [vtypes]"};
    sc.background.vtype = *vt;
  }
  return sc;
}

Status apply_assignments(Scenario& sc, const std::vector<std::string>& assignments) {
  for (const auto& a : assignments) AC_TRY(sc.params.apply_assignment(a, "--set"));
  return sc.resolve("--set");
}

fs::path cache_dir() {
  if (const char* d = std::getenv("AUTOCAST_CACHE_DIR")) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME")) return fs::path(x) / "autocast";
  if (const char* h = std::getenv("HOME")) return fs::path(h) / ".cache" / "autocast";
  return fs::temp_directory_path() / "autocast-cache";
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace

const VTypeSpec* Scenario::find_vtype(const std::string& id) const {
  for (const auto& v : vtypes)
    if (v.id == id) return &v;
  return nullptr;
}

Status Scenario::resolve(const std::string& where) {
  AC_ASSIGN_OR_RETURN(config, resolve_config(params, where));
  for (auto& a : actors) a.speed_kmh = a.speed_param.empty() ? 0.0 : params.get_double(a.speed_param);
  return ok_status();
}

const ActorSpec* Scenario::find_actor(const std::string& id) const {
  for (const auto& a : actors)
    if (a.id == id) return &a;
  return nullptr;
}

fs::path scenario_dir() {
  if (const char* d = std::getenv("AUTOCAST_SCENARIO_DIR")) return d;
  return fs::path(AUTOCAST_SOURCE_DIR) / "scenarios";
}

std::vector<std::string> builtin_scenarios() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(scenario_dir(), ec))
    if (e.is_directory(ec) && exists_nothrow(e.path() / "scenario.toml")) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

Expected<Scenario> load_scenario(const std::string& name_or_path, const std::vector<std::string>& assignments) {
  // A SUMO configuration of the user's own (sweep files list them as scenarios too).
  if (name_or_path.ends_with(".sumocfg")) return sumocfg_scenario(name_or_path, assignments);
  fs::path file;
  if (name_or_path.ends_with(".toml")) {
    file = name_or_path;
  } else {
    file = scenario_dir() / name_or_path / "scenario.toml";
    if (!exists_nothrow(file)) {
      std::string list;
      for (const auto& n : builtin_scenarios()) list += (list.empty() ? "" : ", ") + n;
      return Error{"--scenario: unknown scenario '" + name_or_path + "' (expected one of: " + list + ", or a path to a .toml)"};
    }
  }
  auto sc = parse_scenario(file);
  if (!sc) return sc;
  if (auto st = apply_assignments(*sc, assignments); !st) return st.error();
  if (const auto r = sc->config.cooperation.rsu; r == RsuPlacement::kNone || r == RsuPlacement::kList)
    return Error{"--set rsu = '" + sc->params.get_string("rsu") + "': none and RSU lists are for --sumocfg runs; " + sc->name +
                 " takes auto, junction or cluster_head"};
  return sc;
}

std::string sumocfg_scenario_name(const fs::path& sumocfg) {
  const fs::path abs = fs::absolute(sumocfg).lexically_normal();
  const std::string folder = abs.parent_path().filename().string();
  return "sumocfg:" + (folder.empty() ? "" : folder + "/") + abs.filename().string();
}

Expected<Scenario> sumocfg_scenario(const fs::path& sumocfg, const std::vector<std::string>& assignments) {
  if (!exists_nothrow(sumocfg)) return Error{"--sumocfg: " + sumocfg.string() + ": file not found"};
  Scenario sc;
  sc.name = sumocfg_scenario_name(sumocfg);
  sc.description = "user SUMO configuration";
  sc.file = fs::absolute(sumocfg);
  sc.sumocfg = fs::absolute(sumocfg);
  AC_ASSIGN_OR_RETURN(const SumoConfigFiles files, read_sumocfg(sumocfg));
  sc.sumocfg_net = files.net;
  // What SUMO reads (the configuration, its net, route and additional files): the run id covers them.
  const auto add_input = [&](const char* role, const fs::path& p) -> Status {
    AC_ASSIGN_OR_RETURN(InputFile f, digest_file(role, p));
    sc.inputs.push_back(std::move(f));
    return ok_status();
  };
  AC_TRY(add_input("sumocfg", sumocfg));
  AC_TRY(add_input("net", files.net));
  for (const auto& r : files.routes) AC_TRY(add_input("route", r));
  for (const auto& a : files.additionals) AC_TRY(add_input("additional", a));
  AC_CHECK(sc.params.set("timeout_s", 60.0, "default").ok());
  if (auto st = apply_assignments(sc, assignments); !st) return st.error();
  // What needs scenario actors is bad input here, before anything runs.
  if (sc.config.cooperation.rsu == RsuPlacement::kClusterHead && sc.config.cooperates())
    return Error{"--set rsu = cluster_head: a --sumocfg run has no ego to be cluster head (use auto or junction)"};
  if (sc.config.attack.active())
    return Error{"--sumocfg: attack.* needs scenario actors (the ego, occluders); not supported on a SUMO configuration"};
  if (sc.config.cooperation.rsu == RsuPlacement::kList) {
    AC_ASSIGN_OR_RETURN(sc.rsu_sites, resolve_rsu_sites(sc.config.cooperation.rsu_list, sc.params.get_string("rsu"), sc.sumocfg_net));
  }
  return sc;
}

Expected<fs::path> build_network(const fs::path& prefix) {
  // Key the cache on the content of the inputs, so editing a plain XML file rebuilds the net.
  std::string content;
  std::vector<std::pair<std::string, fs::path>> inputs;
  for (const auto& [flag, ext] : {std::pair{"-n", ".nod.xml"}, {"-e", ".edg.xml"}, {"-x", ".con.xml"}, {"-i", ".tll.xml"}}) {
    fs::path p = prefix;
    p += ext;
    if (exists_nothrow(p)) {
      inputs.emplace_back(flag, p);
      content += std::string(ext) + "\n" + read_file(p);
    } else if (std::string(ext) == ".nod.xml" || std::string(ext) == ".edg.xml") {
      return Error{p.string() + ": missing SUMO plain XML file"};
    }
  }
  const std::string options = "--no-turnarounds --offset.disable-normalization --no-warnings";
  content += options;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(content)));
  const fs::path dir = cache_dir() / "nets";
  const fs::path out = dir / (prefix.filename().string() + "-" + hex + ".net.xml");
  if (exists_nothrow(out)) return out;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error{dir.string() + ": cannot create the network cache directory: " + ec.message()};
  const fs::path tmp = dir / (out.filename().string() + ".tmp" + std::to_string(::getpid()));
  const fs::path log = dir / (out.filename().string() + ".log" + std::to_string(::getpid()));
  std::string cmd = "netconvert";
  for (const auto& [flag, p] : inputs) cmd += " " + std::string(flag) + " '" + p.string() + "'";
  cmd += " " + options + " -o '" + tmp.string() + "' > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::string msg = read_file(log);
    fs::remove(tmp, ec);
    fs::remove(log, ec);
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
    return Error{prefix.string() + ": netconvert failed (is the sumo package installed?): " + msg};
  }
  fs::remove(log, ec);
  fs::rename(tmp, out, ec);  // atomic: a concurrent worker either sees no file or the whole file
  if (ec) return Error{out.string() + ": cannot move the built network into place: " + ec.message()};
  return out;
}

}  // namespace autocast::scenarios
