// YAML field readers shared by the configuration loaders: every problem is reported as
// "<file>:<line>: field '<dotted.name>': <problem>" (ConfigError).
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "hil/config/airframe_file.hpp"

namespace hil::config::detail {

inline std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Where a problem is: the file, the node's line and the dotted field name.
struct Where {
  std::string source;
  YAML::Mark mark;
  std::string field;
};

[[noreturn]] inline void fail(const Where& w, const std::string& problem) {
  std::ostringstream s;
  s << w.source;
  if (w.mark.line >= 0) s << ":" << (w.mark.line + 1);
  s << ": field '" << w.field << "': " << problem;
  throw ConfigError(s.str());
}

inline std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// A YAML mapping whose keys must all be in `allowed`; reads fields by name.
class Map {
 public:
  Map(const YAML::Node& node, std::string source, std::string path, std::vector<std::string> allowed)
      : node_(node), source_(std::move(source)), path_(std::move(path)), allowed_(std::move(allowed)) {
    if (!node_.IsMap())
      fail({source_, node_.Mark(), path_.empty() ? "(top level)" : path_}, "expected a mapping of keys to values");
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
        fail({source_, kv.first.Mark(), field(key)}, "unknown key (allowed here: " + join(allowed_) + ")");
      }
    }
  }

  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) const { return node_[key].IsDefined() && !node_[key].IsNull(); }
  Where where(const std::string& key) const { return {source_, has(key) ? node_[key].Mark() : node_.Mark(), field(key)}; }
  YAML::Node get(const std::string& key) const {
    if (!has(key)) fail(where(key), "missing (required)");
    return node_[key];
  }
  const std::string& source() const { return source_; }

  double number(const std::string& key) const { return to_number(get(key), where(key)); }
  double number_or(const std::string& key, double fallback) const { return has(key) ? number(key) : fallback; }
  std::string text(const std::string& key) const {
    const YAML::Node n = get(key);
    if (!n.IsScalar()) fail(where(key), "expected a string");
    return n.as<std::string>();
  }

  static double to_number(const YAML::Node& n, const Where& w) {
    if (!n.IsScalar()) fail(w, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(w, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(w, "must be a finite number, got '" + n.Scalar() + "'");
    return v;
  }

  Eigen::Vector3d vec3(const std::string& key) const {
    const YAML::Node n = get(key);
    const Where w = where(key);
    if (!n.IsSequence() || n.size() != 3) fail(w, "expected a list of 3 numbers [x, y, z]");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = to_number(n[i], {source_, n[i].Mark(), w.field + "[" + std::to_string(i) + "]"});
    return v;
  }

 private:
  YAML::Node node_;
  std::string source_;
  std::string path_;
  std::vector<std::string> allowed_;
};

inline void require(bool ok, const Where& w, const std::string& problem) {
  if (!ok) fail(w, problem);
}

inline core::SpinDirection spin_from(const Map& m, const std::string& key) {
  const std::string s = m.text(key);
  if (s == "ccw") return core::SpinDirection::kCcw;
  if (s == "cw") return core::SpinDirection::kCw;
  fail(m.where(key), "expected 'ccw' or 'cw', got '" + s + "'");
}

}  // namespace hil::config::detail
