// Internal (not installed): a thin reader over yaml-cpp that knows the file and the field path of
// every node, so that every validation error reads "<file>: <path>: <what>, got <value>", and
// that records which keys of a mapping were read so that unknown keys are errors.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace skein::cosim::detail {

// The value as it was written (flow style, one line), for messages.
std::string show(const YAML::Node& node);

[[noreturn]] void fail(const std::string& origin, const std::string& path, const std::string& what);
[[noreturn]] void fail_value(const std::string& origin, const std::string& path,
                             const std::string& what, const YAML::Node& value);

class Reader {
 public:
  Reader(YAML::Node node, std::string origin, std::string path);

  const std::string& path() const { return path_; }
  const std::string& origin() const { return origin_; }
  const YAML::Node& node() const { return node_; }
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  bool is_null() const { return !node_.IsDefined() || node_.IsNull(); }

  // mapping access: marks the key as known
  bool has(const std::string& key);
  Reader child(const std::string& key);          // must exist
  Reader child_or_null(const std::string& key);  // may be absent (then is_null())
  // sequence access
  std::size_t size() const { return node_.size(); }
  Reader at(std::size_t i) const;

  // scalars (this node)
  double as_double() const;  // finite
  int64_t as_int() const;
  bool as_bool() const;
  std::string as_string() const;  // non-empty scalar
  std::vector<double> as_doubles(std::size_t n_min, std::size_t n_max) const;
  Eigen::VectorXd as_vector(std::size_t n) const;  // exactly n finite numbers
  std::vector<std::string> as_strings() const;     // a sequence of strings (or one string)
  std::string as_choice(const std::vector<std::string>& choices) const;

  // a mapping's keys that were never asked for are errors
  void finish(const std::vector<std::string>& also_allowed = {}) const;
  void require_map() const;
  void require_sequence() const;

  [[noreturn]] void fail(const std::string& what) const;        // "..., got <value>"
  [[noreturn]] void fail_plain(const std::string& what) const;  // no value shown

  // helpers: optional field with default, checked by `check` (returns "" if fine, else message)
  double get_double(const std::string& key, double def,
                    const std::function<std::string(double)>& check = {});
  double req_double(const std::string& key, const std::function<std::string(double)>& check = {});
  int64_t get_int(const std::string& key, int64_t def,
                  const std::function<std::string(int64_t)>& check = {});
  bool get_bool(const std::string& key, bool def);
  std::string get_string(const std::string& key, const std::string& def);

 private:
  YAML::Node node_;
  std::string origin_;
  std::string path_;
  std::set<std::string> known_;
};

std::string join_path(const std::string& path, const std::string& key);

// Strict UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool is_valid_utf8(const std::string& s);
// Throws (fail) at the first key given twice in a mapping, naming both lines, or when the document
// expands (through aliases) to more nodes than any scenario has.
void check_no_duplicate_keys(const YAML::Node& node, const std::string& origin,
                             const std::string& path);

// checks used with the helpers
std::function<std::string(double)> positive();
std::function<std::string(double)> non_negative();
std::function<std::string(double)> at_least(double lo);
std::function<std::string(double)> in_range(double lo, double hi);
std::function<std::string(int64_t)> int_at_least(int64_t lo);
std::function<std::string(int64_t)> int_in_range(int64_t lo, int64_t hi);

// Apply one override at a dotted path. Path elements address mapping keys, sequence indices
// ("vehicles.1") or sequence elements by their `name` field ("vehicles.leader"). The value is
// deep-merged into a mapping, else replaces. Creates missing mapping keys (validation catches
// misspellings as unknown keys). Throws std::invalid_argument with `origin` on a bad path.
void apply_override(YAML::Node root, const std::string& dotted_path, const YAML::Node& value,
                    const std::string& origin);
void deep_merge(YAML::Node target, const YAML::Node& source);

}  // namespace skein::cosim::detail
