#pragma once
// A rig configuration: a TOML document addressed by dotted keys ("contact.stem-steel.restitution"),
// with typed getters that remember which keys were read so that a misspelt key in a file is an error
// (require_all_used) instead of a silently ignored setting.
//
// Key paths: segments are separated by '.', may contain '-', and a numeric segment indexes an array
// ("walls.0.height" for the first [[walls]] table). The empty key "" is the root table.
//
// Includes: a top-level `include = ["base.toml", ...]` (or a single string) names files relative to
// the including file. Included files are defaults: later includes override earlier ones and the
// including file overrides them all; tables merge key by key, other values are replaced whole.
//
// Thread safety: const members may be called concurrently (the used-key record is locked); set() may
// not run concurrently with anything else on the same object. Copies are independent, including
// their used-key records.
#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dem/math.hpp"

namespace demcal::experiments {

// Every error about config content: parse errors, missing keys, wrong types, unknown keys.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Closed interval of accepted values; `what` names the quantity in error messages
// ("expected a restitution coefficient in [0, 1], got -0.2"). Use +-infinity for open ends.
struct Range {
  double min;
  double max;
  std::string what = "a number";
};

class Config {
 public:
  Config();  // empty root table, origin "<empty>"

  static Config load(const std::filesystem::path& file);
  // `origin` names the text in error messages; includes resolve relative to its directory.
  static Config parse(std::string_view text, std::string origin);

  const std::string& origin() const { return origin_; }

  // Typed getters. Each records `key` as used, also when it is absent and a default is returned.
  double get_double(const std::string& key) const;  // integers are accepted
  double get_double(const std::string& key, double default_value) const;
  double get_double(const std::string& key, const Range& range) const;
  double get_double(const std::string& key, double default_value, const Range& range) const;
  // Integer-valued floats (3.0) are accepted, other floats are not.
  std::int64_t get_int(const std::string& key) const;
  std::int64_t get_int(const std::string& key, std::int64_t default_value) const;
  std::int64_t get_int(const std::string& key, const Range& range) const;
  std::int64_t get_int(const std::string& key, std::int64_t default_value, const Range& range) const;
  bool get_bool(const std::string& key) const;
  bool get_bool(const std::string& key, bool default_value) const;
  std::string get_string(const std::string& key) const;
  std::string get_string(const std::string& key, const std::string& default_value) const;
  std::string get_choice(const std::string& key, const std::vector<std::string>& allowed) const;
  std::string get_choice(const std::string& key, const std::vector<std::string>& allowed,
                         const std::string& default_value) const;
  std::vector<double> get_double_array(const std::string& key) const;
  std::vector<double> get_double_array(const std::string& key,
                                       const std::vector<double>& default_value) const;
  dem::Vec3 get_vec3(const std::string& key) const;  // an array of exactly three numbers
  dem::Vec3 get_vec3(const std::string& key, const dem::Vec3& default_value) const;

  bool has(const std::string& key) const;
  // The directory of the file that wrote `key`, against which a relative path in its value resolves
  // (a key from an included file resolves next to that file); `fallback` for a --set value or a key
  // without a file.
  std::filesystem::path directory_of(const std::string& key, const std::filesystem::path& fallback) const;
  // Names directly under a table, sorted (for an array: its indices "0", "1", ... in order). A missing
  // key gives an empty list. Listing does not mark anything as used.
  std::vector<std::string> children(const std::string& key) const;
  // The subset of children() whose values are tables.
  std::vector<std::string> subtable_keys(const std::string& key) const;

  // Marks a key, or a whole table, as handled by someone other than the getters (e.g. a section that
  // another layer reads), so require_all_used does not report it.
  void mark_used(const std::string& key) const;

  // `--set key=value`: the text is parsed as a TOML value (number, bool, quoted string, array, inline
  // table); anything else that is not an attempt at a string or array (a bare word) is taken as a
  // string. Creates intermediate tables. A table cannot be replaced by a non-table.
  void set(const std::string& key, const std::string& value_text);
  void set(const std::string& key, const char* value_text) { set(key, std::string(value_text)); }
  void set(const std::string& key, double value);  // a bool would arrive as 1.0: use set(key, "true")
  // "key=value" text, as --set and a study's `set` lists give it, applied with set(key, value); false
  // (and nothing set) when there is no '=' or no key before it.
  bool set_assignment(const std::string& text);

  // Every value present in the config that no getter read, as "FILE:LINE: unknown key 'a.b'".
  std::vector<std::string> unused_keys() const;
  // Throws ConfigError listing unused_keys(), one per line.
  void require_all_used() const;

  nlohmann::json to_json() const;  // the fully resolved config (includes merged, overrides applied)
  // Deterministic text of the resolved config: one "dotted.key = value" line per value, keys sorted,
  // floats with 17 significant digits. Independent of key order and formatting in the source text.
  std::string canonical() const;
  std::uint64_t hash() const;  // fnv1a64(canonical())

 private:
  struct Location {
    std::string file;  // a path, or "--set key" for overrides
    int line = 0;      // 0 when there is no line (overrides)
  };
  // The used-key record: copyable, lockable.
  class UsedKeys {
   public:
    UsedKeys() = default;
    UsedKeys(const UsedKeys& other);
    UsedKeys& operator=(const UsedKeys& other);
    void insert(const std::string& key);
    std::set<std::string> snapshot() const;

   private:
    mutable std::mutex mutex_;
    std::set<std::string> keys_;
  };

  const toml::node* find(const std::string& key) const;  // nullptr when absent
  const toml::node& require(const std::string& key, const std::string& expected) const;
  std::string where(const std::string& key) const;  // "FILE:LINE", "--set key" or the origin
  [[noreturn]] void fail_type(const std::string& key, const std::string& expected,
                              const toml::node& got) const;
  double number_at(const std::string& key, const toml::node& node, const std::string& expected) const;
  std::int64_t integer_at(const std::string& key, const toml::node& node, const std::string& expected) const;
  void check_range(const std::string& key, double value, const Range& range) const;
  void replace_value(const std::string& key, toml::node&& value);

  toml::table root_;
  std::string origin_;
  std::map<std::string, Location> locations_;  // dotted key -> where its value was written
  mutable UsedKeys used_;                      // reading is const but is recorded

  friend struct ConfigLoader;
};

// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
std::uint64_t fnv1a64(std::string_view text);

}  // namespace demcal::experiments
