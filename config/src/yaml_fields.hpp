// YAML field readers shared by the configuration loaders: every problem is reported as
// "<file>:<line>: field '<dotted.name>': <problem>" (ConfigError).
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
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

  bool flag(const std::string& key) const {
    const YAML::Node n = get(key);
    bool b = false;
    if (!n.IsScalar()) fail(where(key), "expected true or false");
    if (!YAML::convert<bool>::decode(n, b)) fail(where(key), "expected true or false, got '" + n.Scalar() + "'");
    return b;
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

inline bool whole(double v) { return v == std::floor(v); }
inline std::string unless(bool ok, const std::string& why) { return ok ? "" : why; }

// The YAML of a configuration file; `what` names it in the error ("the drill file").
inline YAML::Node load_yaml_file(const std::string& path, const std::string& what) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open " + what);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
}

// One row of a configuration file's key table (each key stated once): the key, how it is
// read and checked into the struct S, and how it is written (empty for files never
// written). The unknown-key check, the load and the save all walk the table in its order, so
// a row may check against the rows before it. `read` is called whether or not the key is
// there: a required key fails when absent, an optional one keeps the struct's default.
// (A constructor rather than a default member initializer: GCC 12 fails on the latter in
// some tables.)
template <class S>
struct Field {
  using Read = std::function<void(const Map&, const char*, S&)>;
  using Write = std::function<void(YAML::Emitter&, const char*, const S&)>;
  Field(const char* k, Read r, Write w = nullptr) : key(k), read(std::move(r)), write(std::move(w)) {}
  const char* key;
  Read read;
  Write write;
};

// `node` as a mapping of the table's keys (any other key is refused), read row by row; the
// mapping is returned for checks across rows.
template <class S>
Map read_fields(const YAML::Node& node, const std::string& source, const std::string& path, const std::vector<Field<S>>& fields,
                S& s) {
  std::vector<std::string> keys;
  for (const Field<S>& f : fields) keys.push_back(f.key);
  const Map m(node, source, path, keys);
  for (const Field<S>& f : fields) f.read(m, f.key, s);
  return m;
}

template <class S>
void write_fields(YAML::Emitter& e, const std::vector<Field<S>>& fields, const S& s) {
  for (const Field<S>& f : fields) f.write(e, f.key, s);
}

// A nested mapping with a table of its own (e.g. a drill's `failsafe:`), read when present;
// written only when one of its rows writes something (an empty section is left out, not `{}`).
template <class S>
Field<S> section(const char* key, std::vector<Field<S>> fields) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            if (m.has(k)) read_fields(m.get(k), m.source(), m.field(k), fields, s);
          },
          [=](YAML::Emitter& e, const char* k, const S& s) {
            YAML::Emitter probe;  // what the rows write, to know whether they write anything
            probe << YAML::BeginMap;
            write_fields(probe, fields, s);
            probe << YAML::EndMap;
            if (YAML::Load(probe.c_str()).size() == 0) return;
            e << YAML::Key << k << YAML::Value << YAML::BeginMap;
            write_fields(e, fields, s);
            e << YAML::EndMap;
          }};
}

// What a number row does when its key is absent: keeps the struct's default, checks that
// default too (it may not fit a row before it), or refuses.
enum class IfAbsent { kKeepDefault, kCheckDefault, kFail };

// A number member (double, int, or whole number): `check` returns what is wrong ("" if fine).
template <class S, class T>
Field<S> number(const char* key, T S::*member, std::type_identity_t<std::function<std::string(double, const S&)>> check,
                IfAbsent absent = IfAbsent::kKeepDefault) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            if (absent == IfAbsent::kKeepDefault && !m.has(k)) return;
            const double v = absent == IfAbsent::kCheckDefault && !m.has(k) ? static_cast<double>(s.*member) : m.number(k);
            if (const std::string why = check(v, s); !why.empty()) fail(m.where(k), why);
            s.*member = static_cast<T>(v);
          },
          [=](YAML::Emitter& e, const char* k, const S& s) { e << YAML::Key << k << YAML::Value << s.*member; }};
}

// A flag; `always` false: written only when set (files without it unchanged).
template <class S>
Field<S> boolean(const char* key, bool S::*member, bool always = true) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            if (m.has(k)) s.*member = m.flag(k);
          },
          [=](YAML::Emitter& e, const char* k, const S& s) {
            if (always || s.*member) e << YAML::Key << k << YAML::Value << s.*member;
          }};
}

// A text; `check` as for numbers; not written when empty unless `always`.
template <class S>
Field<S> text(const char* key, std::string S::*member, bool required = false, bool always = false,
              std::function<std::string(const std::string&)> check = nullptr) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            if (!required && !m.has(k)) return;
            s.*member = m.text(k);
            if (check) {
              if (const std::string why = check(s.*member); !why.empty()) fail(m.where(k), why);
            }
          },
          [=](YAML::Emitter& e, const char* k, const S& s) {
            if (always || !(s.*member).empty()) e << YAML::Key << k << YAML::Value << s.*member;
          }};
}

// `key: [x, y, z]`.
inline void emit_vec3(YAML::Emitter& e, const char* key, const Eigen::Vector3d& v) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) e << v[i];
  e << YAML::EndSeq;
}

template <class S>
Field<S> vec3(const char* key, Eigen::Vector3d S::*member) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            if (m.has(k)) s.*member = m.vec3(k);
          },
          [=](YAML::Emitter& e, const char* k, const S& s) { emit_vec3(e, k, s.*member); }};
}

// A flag a file may leave to another one (absent: none, and not written).
template <class S>
Field<S> optional_boolean(const char* key, std::optional<bool> S::*member) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            if (m.has(k)) s.*member = m.flag(k);
          },
          [=](YAML::Emitter& e, const char* k, const S& s) {
            if (s.*member) e << YAML::Key << k << YAML::Value << *(s.*member);
          }};
}

// One of an enum's names: `parse` reads and checks it, to_string(E) writes it back.
template <class S, class E>
Field<S> choice(const char* key, E S::*member, E (*parse)(const Map&, const std::string&), bool required = false) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            if (required || m.has(k)) s.*member = parse(m, k);
          },
          [=](YAML::Emitter& e, const char* k, const S& s) { e << YAML::Key << k << YAML::Value << to_string(s.*member); }};
}

// As choice, for a setting that may be left to another file (absent: not written).
template <class S, class E>
Field<S> optional_choice(const char* key, std::optional<E> S::*member, E (*parse)(const Map&, const std::string&)) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            if (m.has(k)) s.*member = parse(m, k);
          },
          [=](YAML::Emitter& e, const char* k, const S& s) {
            if (s.*member) e << YAML::Key << k << YAML::Value << to_string(*(s.*member));
          }};
}

// `name:`, by default the file's stem (drill and campaign files; S has `source`); always
// written, as the file written may have another stem.
template <class S>
Field<S> name_or_file_stem(const char* key, std::string S::*member) {
  return {key,
          [=](const Map& m, const char* k, S& s) {
            s.*member = m.has(k) ? m.text(k) : std::filesystem::path(s.source).stem().string();
          },
          [=](YAML::Emitter& e, const char* k, const S& s) { e << YAML::Key << k << YAML::Value << s.*member; }};
}

inline core::SpinDirection spin_from(const Map& m, const std::string& key) {
  const std::string s = m.text(key);
  if (s == "ccw") return core::SpinDirection::kCcw;
  if (s == "cw") return core::SpinDirection::kCw;
  fail(m.where(key), "expected 'ccw' or 'cw', got '" + s + "'");
}

}  // namespace hil::config::detail
