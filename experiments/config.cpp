#include "experiments/config.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <tuple>
#include <utility>

namespace demcal::experiments {

namespace {

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> segments;
  if (key.empty()) return segments;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    const std::string segment = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (segment.empty()) throw ConfigError("malformed config key '" + key + "' (empty segment)");
    segments.push_back(segment);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return segments;
}

std::string join_key(const std::string& prefix, const std::string& segment) {
  return prefix.empty() ? segment : prefix + "." + segment;
}

bool is_index(const std::string& segment) {
  return !segment.empty() && segment.size() < 10 &&
         std::all_of(segment.begin(), segment.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Shortest text that reads back to the same double (for messages).
std::string shortest(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, result.ptr);
}

// 17 significant digits, always recognisable as a float (canonical text).
std::string float17(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string text(buf);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string key_text(const std::string& segment) {
  const bool bare = !segment.empty() && std::all_of(segment.begin(), segment.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
  return bare ? segment : quote(segment);
}

template <typename T>
std::string streamed(const T& v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// TOML-like inline text of a value; floats with `format_float`.
std::string inline_text(const toml::node& node, const std::function<std::string(double)>& format_float) {
  if (const auto* t = node.as_table()) {
    std::string out = "{";
    bool first = true;
    for (const auto& [k, v] : *t) {
      out += (first ? "" : ", ") + key_text(std::string(k.str())) + " = " + inline_text(v, format_float);
      first = false;
    }
    return out + "}";
  }
  if (const auto* a = node.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i)
      out += (i ? ", " : "") + inline_text(*a->get(i), format_float);
    return out + "]";
  }
  if (const auto* s = node.as_string()) return quote(s->get());
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* f = node.as_floating_point()) return format_float(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* d = node.as_date()) return streamed(d->get());
  if (const auto* t = node.as_time()) return streamed(t->get());
  if (const auto* dt = node.as_date_time()) return streamed(dt->get());
  return "?";
}

std::string describe(const toml::node& node) {
  if (node.is_table()) return "a table";
  return inline_text(node, shortest);
}

// "'a.b' is the value 1, not a table", for a path that is walked through as if it were a table.
std::string not_a_table(const std::string& path, const toml::node& node) {
  return "'" + path + "' is " + (node.is_array() ? "the array " : "the value ") + describe(node) +
         ", not a table";
}

bool is_array_of_tables(const toml::node& node) {
  const auto* a = node.as_array();
  return a && !a->empty() && a->is_array_of_tables();
}

// Calls `visit(path, node)` for every node below `node` (tables and array elements), depth first.
void for_each_path(const toml::node& node, const std::string& path,
                   const std::function<void(const std::string&, const toml::node&)>& visit) {
  if (const auto* t = node.as_table()) {
    for (const auto& [k, v] : *t) {
      const std::string child = join_key(path, std::string(k.str()));
      visit(child, v);
      for_each_path(v, child, visit);
    }
  } else if (const auto* a = node.as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string child = join_key(path, std::to_string(i));
      visit(child, *a->get(i));
      for_each_path(*a->get(i), child, visit);
    }
  }
}

// Moves any concrete node (table, array, value<T>) into `table[key]`.
void assign(toml::table& table, const std::string& key, toml::node&& value) {
  std::move(value).visit(
      [&](auto&& concrete) { table.insert_or_assign(key, std::forward<decltype(concrete)>(concrete)); });
}

void assign(toml::array& array, std::size_t index, toml::node&& value) {
  std::move(value).visit([&](auto&& concrete) {
    array.replace(array.cbegin() + index, std::forward<decltype(concrete)>(concrete));
  });
}

template <typename Map>
void erase_subtree(Map& map, const std::string& key) {
  map.erase(key);
  const std::string prefix = key + ".";
  for (auto it = map.lower_bound(prefix);
       it != map.end() && it->first.compare(0, prefix.size(), prefix) == 0;)
    it = map.erase(it);
}

std::string read_text_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Loading: parse, resolve includes, merge, remember where every value was written. Source positions
// are recorded right after parsing because toml++ does not copy them along with nodes.

struct ConfigLoader {
  using Location = Config::Location;
  struct Document {
    toml::table root;
    std::map<std::string, Location> locations;
  };

  static Document parse_document(std::string_view text, const std::string& origin,
                                 std::vector<std::filesystem::path>& include_stack) {
    Document doc;
    try {
      doc.root = toml::parse(text, origin);
    } catch (const toml::parse_error& e) {
      const auto& begin = e.source().begin;
      throw ConfigError(origin + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column) +
                        ": " + std::string(e.description()));
    }
    for_each_path(doc.root, "", [&](const std::string& path, const toml::node& node) {
      doc.locations[path] = Location{origin, static_cast<int>(node.source().begin.line)};
    });
    check_addressable(doc.root, doc.locations, origin);

    Document merged;
    if (const toml::node* include = doc.root.get("include")) {
      for (const std::string& name : include_names(*include, doc.locations["include"])) {
        const std::filesystem::path file =
            (std::filesystem::path(origin).parent_path() / name).lexically_normal();
        const std::filesystem::path identity = std::filesystem::weakly_canonical(file);
        const std::string at = format(doc.locations["include"]) + ": include '" + name + "'";
        if (std::find(include_stack.begin(), include_stack.end(), identity) != include_stack.end())
          throw ConfigError(at + ": include cycle through '" + file.string() + "'");
        if (!std::filesystem::is_regular_file(file))
          throw ConfigError(at + ": cannot read '" + file.string() + "'");
        include_stack.push_back(identity);
        Document included = parse_document(read_text_file(file), file.string(), include_stack);
        include_stack.pop_back();
        merge(merged, std::move(included));
      }
      doc.root.erase("include");
      erase_subtree(doc.locations, "include");
    }
    merge(merged, std::move(doc));
    return merged;
  }

  static std::string format(const Location& loc) {
    return loc.line > 0 ? loc.file + ":" + std::to_string(loc.line) : loc.file;
  }

  // Quoted keys that are empty or contain '.' cannot be named by a dotted key.
  static void check_addressable(const toml::table& root, const std::map<std::string, Location>& locations,
                                const std::string& origin) {
    std::function<void(const toml::node&, const std::string&)> walk = [&](const toml::node& node,
                                                                          const std::string& path) {
      if (const auto* t = node.as_table()) {
        for (const auto& [k, v] : *t) {
          const std::string segment(k.str());
          const std::string child = join_key(path, segment);
          if (segment.empty() || segment.find('.') != std::string::npos) {
            const auto it = locations.find(child);
            throw ConfigError((it != locations.end() ? format(it->second) : origin) + ": key " +
                              quote(segment) +
                              " cannot be addressed by a dotted key (it is empty or contains '.')");
          }
          walk(v, child);
        }
      } else if (const auto* a = node.as_array()) {
        for (std::size_t i = 0; i < a->size(); ++i) walk(*a->get(i), join_key(path, std::to_string(i)));
      }
    };
    walk(root, "");
  }

  static std::vector<std::string> include_names(const toml::node& include, const Location& loc) {
    std::vector<std::string> names;
    if (const auto* s = include.as_string()) {
      names.push_back(s->get());
    } else if (const auto* a = include.as_array(); a && a->is_homogeneous<std::string>()) {
      for (const auto& e : *a) names.push_back(e.as_string()->get());
    } else {
      throw ConfigError(format(loc) +
                        ": key 'include': expected a file name or an array of file names, got " +
                        describe(include));
    }
    return names;
  }

  // `overlay` wins: tables merge key by key, anything else replaces the base value whole.
  static void merge(Document& base, Document&& overlay) {
    merge_tables(base.root, overlay.root, "", base.locations);
    for (auto& [path, loc] : overlay.locations) base.locations[path] = std::move(loc);
  }

  static void merge_tables(toml::table& base, toml::table& overlay, const std::string& prefix,
                           std::map<std::string, Location>& base_locations) {
    for (auto& [k, v] : overlay) {
      const std::string key(k.str());
      toml::node* existing = base.get(key);
      if (existing && existing->is_table() && v.is_table()) {
        merge_tables(*existing->as_table(), *v.as_table(), join_key(prefix, key), base_locations);
      } else {
        erase_subtree(base_locations, join_key(prefix, key));
        assign(base, key, std::move(v));
      }
    }
  }
};

// ---------------------------------------------------------------------------------------------------

Config::UsedKeys::UsedKeys(const UsedKeys& other) : keys_(other.snapshot()) {}

Config::UsedKeys& Config::UsedKeys::operator=(const UsedKeys& other) {
  if (this != &other) {
    std::set<std::string> copy = other.snapshot();
    std::lock_guard lock(mutex_);
    keys_ = std::move(copy);
  }
  return *this;
}

void Config::UsedKeys::insert(const std::string& key) {
  std::lock_guard lock(mutex_);
  keys_.insert(key);
}

std::set<std::string> Config::UsedKeys::snapshot() const {
  std::lock_guard lock(mutex_);
  return keys_;
}

Config::Config() : origin_("<empty>") {}

Config Config::load(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file))
    throw ConfigError("cannot read config file '" + file.string() + "'");
  return parse(read_text_file(file), file.string());
}

Config Config::parse(std::string_view text, std::string origin) {
  std::vector<std::filesystem::path> include_stack;
  if (std::filesystem::is_regular_file(origin))
    include_stack.push_back(std::filesystem::weakly_canonical(origin));
  ConfigLoader::Document doc = ConfigLoader::parse_document(text, origin, include_stack);
  Config cfg;
  cfg.root_ = std::move(doc.root);
  cfg.origin_ = std::move(origin);
  cfg.locations_ = std::move(doc.locations);
  return cfg;
}

std::string Config::where(const std::string& key) const {
  const auto it = locations_.find(key);
  return it != locations_.end() ? ConfigLoader::format(it->second) : origin_;
}

bool Config::set_assignment(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return false;
  set(text.substr(0, eq), text.substr(eq + 1));
  return true;
}

std::filesystem::path Config::directory_of(const std::string& key,
                                           const std::filesystem::path& fallback) const {
  const auto it = locations_.find(key);
  if (it == locations_.end() || it->second.line == 0 || it->second.file.empty()) return fallback;
  const std::filesystem::path parent = std::filesystem::path(it->second.file).parent_path();
  return parent.empty() ? fallback : parent;
}

const toml::node* Config::find(const std::string& key) const {
  const toml::node* node = &root_;
  std::string path;
  for (const std::string& segment : split_key(key)) {
    if (const auto* t = node->as_table()) {
      node = t->get(segment);
    } else if (const auto* a = node->as_array(); a && is_index(segment)) {
      node = a->get(std::stoul(segment));
    } else {
      throw ConfigError(where(path) + ": key '" + key + "': " + not_a_table(path, *node));
    }
    if (!node) return nullptr;
    path = join_key(path, segment);
  }
  return node;
}

const toml::node& Config::require(const std::string& key, const std::string& expected) const {
  const toml::node* node = find(key);
  if (!node) throw ConfigError(origin_ + ": missing key '" + key + "' (expected " + expected + ")");
  return *node;
}

void Config::fail_type(const std::string& key, const std::string& expected, const toml::node& got) const {
  throw ConfigError(where(key) + ": key '" + key + "': expected " + expected + ", got " + describe(got));
}

double Config::number_at(const std::string& key, const toml::node& node, const std::string& expected) const {
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = node.as_floating_point()) return f->get();
  fail_type(key, expected, node);
}

std::int64_t Config::integer_at(const std::string& key, const toml::node& node,
                                const std::string& expected) const {
  if (const auto* i = node.as_integer()) return i->get();
  if (const auto* f = node.as_floating_point()) {
    const double v = f->get();
    // 2^63 is exactly representable; anything from there up does not fit.
    if (std::isfinite(v) && v == std::trunc(v) && v >= -9223372036854775808.0 && v < 9223372036854775808.0)
      return static_cast<std::int64_t>(v);
  }
  fail_type(key, expected, node);
}

namespace {
std::string range_text(const Range& range) {
  return range.what + " in [" + shortest(range.min) + ", " + shortest(range.max) + "]";
}
}  // namespace

void Config::check_range(const std::string& key, double value, const Range& range) const {
  if (!(value >= range.min && value <= range.max))
    throw ConfigError(where(key) + ": key '" + key + "': expected " + range_text(range) + ", got " +
                      shortest(value));
}

double Config::get_double(const std::string& key) const {
  used_.insert(key);
  return number_at(key, require(key, "a number"), "a number");
}

double Config::get_double(const std::string& key, double default_value) const {
  used_.insert(key);
  const toml::node* node = find(key);
  return node ? number_at(key, *node, "a number") : default_value;
}

double Config::get_double(const std::string& key, const Range& range) const {
  used_.insert(key);
  const std::string expected = range_text(range);
  const double v = number_at(key, require(key, expected), expected);
  check_range(key, v, range);
  return v;
}

double Config::get_double(const std::string& key, double default_value, const Range& range) const {
  used_.insert(key);
  const toml::node* node = find(key);
  if (!node) return default_value;
  const double v = number_at(key, *node, range_text(range));
  check_range(key, v, range);
  return v;
}

std::int64_t Config::get_int(const std::string& key) const {
  used_.insert(key);
  return integer_at(key, require(key, "an integer"), "an integer");
}

std::int64_t Config::get_int(const std::string& key, std::int64_t default_value) const {
  used_.insert(key);
  const toml::node* node = find(key);
  return node ? integer_at(key, *node, "an integer") : default_value;
}

std::int64_t Config::get_int(const std::string& key, const Range& range) const {
  used_.insert(key);
  const std::string expected = range_text(range);
  const std::int64_t v = integer_at(key, require(key, expected), expected);
  check_range(key, static_cast<double>(v), range);
  return v;
}

std::int64_t Config::get_int(const std::string& key, std::int64_t default_value, const Range& range) const {
  used_.insert(key);
  const toml::node* node = find(key);
  if (!node) return default_value;
  const std::int64_t v = integer_at(key, *node, range_text(range));
  check_range(key, static_cast<double>(v), range);
  return v;
}

bool Config::get_bool(const std::string& key) const {
  used_.insert(key);
  const toml::node& node = require(key, "true or false");
  if (const auto* b = node.as_boolean()) return b->get();
  fail_type(key, "true or false", node);
}

bool Config::get_bool(const std::string& key, bool default_value) const {
  used_.insert(key);
  const toml::node* node = find(key);
  if (!node) return default_value;
  if (const auto* b = node->as_boolean()) return b->get();
  fail_type(key, "true or false", *node);
}

std::string Config::get_string(const std::string& key) const {
  used_.insert(key);
  const toml::node& node = require(key, "a string");
  if (const auto* s = node.as_string()) return s->get();
  fail_type(key, "a string", node);
}

std::string Config::get_string(const std::string& key, const std::string& default_value) const {
  used_.insert(key);
  const toml::node* node = find(key);
  if (!node) return default_value;
  if (const auto* s = node->as_string()) return s->get();
  fail_type(key, "a string", *node);
}

namespace {
std::string choices_text(const std::vector<std::string>& allowed) {
  std::string text = "one of ";
  for (std::size_t i = 0; i < allowed.size(); ++i) text += (i ? ", " : "") + quote(allowed[i]);
  return text;
}
}  // namespace

std::string Config::get_choice(const std::string& key, const std::vector<std::string>& allowed) const {
  used_.insert(key);
  const std::string expected = choices_text(allowed);
  const toml::node& node = require(key, expected);
  const auto* s = node.as_string();
  if (!s || std::find(allowed.begin(), allowed.end(), s->get()) == allowed.end())
    fail_type(key, expected, node);
  return s->get();
}

std::string Config::get_choice(const std::string& key, const std::vector<std::string>& allowed,
                               const std::string& default_value) const {
  return has(key) ? get_choice(key, allowed) : (used_.insert(key), default_value);
}

std::vector<double> Config::get_double_array(const std::string& key) const {
  used_.insert(key);
  const std::string expected = "an array of numbers";
  const toml::node& node = require(key, expected);
  const auto* a = node.as_array();
  if (!a) fail_type(key, expected, node);
  std::vector<double> values;
  values.reserve(a->size());
  for (const auto& e : *a) {
    if (!e.is_number()) fail_type(key, expected, node);
    values.push_back(number_at(key, e, expected));
  }
  return values;
}

std::vector<double> Config::get_double_array(const std::string& key,
                                             const std::vector<double>& default_value) const {
  return has(key) ? get_double_array(key) : (used_.insert(key), default_value);
}

dem::Vec3 Config::get_vec3(const std::string& key) const {
  used_.insert(key);
  const std::string expected = "an array of three numbers [x, y, z]";
  const toml::node& node = require(key, expected);
  const auto* a = node.as_array();
  if (!a || a->size() != 3 ||
      !std::all_of(a->begin(), a->end(), [](const toml::node& e) { return e.is_number(); }))
    fail_type(key, expected, node);
  return dem::Vec3(number_at(key, *a->get(0), expected), number_at(key, *a->get(1), expected),
                   number_at(key, *a->get(2), expected));
}

dem::Vec3 Config::get_vec3(const std::string& key, const dem::Vec3& default_value) const {
  return has(key) ? get_vec3(key) : (used_.insert(key), default_value);
}

bool Config::has(const std::string& key) const { return find(key) != nullptr; }

std::vector<std::string> Config::children(const std::string& key) const {
  const toml::node* node = find(key);
  std::vector<std::string> names;
  if (!node) return names;
  if (const auto* t = node->as_table()) {
    for (const auto& [k, v] : *t) names.emplace_back(k.str());
    std::sort(names.begin(), names.end());
  } else if (const auto* a = node->as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) names.push_back(std::to_string(i));
  } else {
    fail_type(key, "a table", *node);
  }
  return names;
}

std::vector<std::string> Config::subtable_keys(const std::string& key) const {
  std::vector<std::string> names;
  for (const std::string& name : children(key))
    if (find(join_key(key, name))->is_table()) names.push_back(name);
  return names;
}

void Config::mark_used(const std::string& key) const {
  split_key(key);  // rejects malformed keys
  used_.insert(key);
}

// ---------------------------------------------------------------------------------------------------
// Overrides

namespace {
// Text that is clearly an attempt at a quoted string, array or inline table must parse; anything
// else that does not parse as a TOML value is a bare word.
bool looks_structured(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  return first != std::string::npos && std::string_view("[{\"'").find(text[first]) != std::string_view::npos;
}
}  // namespace

void Config::set(const std::string& key, const std::string& value_text) {
  const std::string source = "--set " + key;
  toml::table parsed;
  bool bare_word = false;
  try {
    parsed = toml::parse("v = " + value_text, source);
  } catch (const toml::parse_error& e) {
    if (looks_structured(value_text))
      throw ConfigError(source + ": cannot parse '" + value_text +
                        "' as a TOML value: " + std::string(e.description()));
    bare_word = true;
  }
  toml::node* value = parsed.get("v");
  if (!bare_word && (parsed.size() != 1 || !value))
    throw ConfigError(source + ": '" + value_text + "' is not a single value");
  if (bare_word || value->is_date() || value->is_time() || value->is_date_time()) {
    replace_value(key, toml::value<std::string>(value_text));
  } else {
    replace_value(key, std::move(*value));
  }
}

void Config::set(const std::string& key, double value) { replace_value(key, toml::value<double>(value)); }

void Config::replace_value(const std::string& key, toml::node&& value) {
  const std::string source = "--set " + key;
  const std::vector<std::string> segments = split_key(key);
  if (segments.empty()) throw ConfigError(source + ": an empty key cannot be set");
  toml::node* node = &root_;
  std::string path;
  for (std::size_t i = 0; i + 1 < segments.size(); ++i) {
    const std::string& segment = segments[i];
    toml::node* next = nullptr;
    if (auto* t = node->as_table()) {
      next = t->get(segment);
      if (!next) next = t->insert(segment, toml::table{}).first->second.as_table();
    } else if (auto* a = node->as_array(); a && is_index(segment) && std::stoul(segment) < a->size()) {
      next = a->get(std::stoul(segment));
    } else {
      throw ConfigError(source + ": " + not_a_table(path, *node));
    }
    node = next;
    path = join_key(path, segment);
  }
  const std::string& last = segments.back();
  if (auto* t = node->as_table()) {
    if (const toml::node* existing = t->get(last); existing && existing->is_table() && !value.is_table())
      throw ConfigError(source + ": '" + key + "' is a table; set one of its keys instead");
    assign(*t, last, std::move(value));
  } else if (auto* a = node->as_array(); a && is_index(last) && std::stoul(last) < a->size()) {
    assign(*a, std::stoul(last), std::move(value));
  } else {
    throw ConfigError(source + ": " + not_a_table(path, *node));
  }

  erase_subtree(locations_, key);
  const Location here{source, 0};
  locations_[key] = here;
  for_each_path(*find(key), key, [&](const std::string& p, const toml::node&) { locations_[p] = here; });
}

// ---------------------------------------------------------------------------------------------------
// Unknown keys

std::vector<std::string> Config::unused_keys() const {
  const std::set<std::string> used = used_.snapshot();
  auto is_used = [&](const std::string& path) {
    for (std::string p = path;;) {
      if (used.count(p)) return true;
      const auto dot = p.rfind('.');
      if (dot == std::string::npos) return used.count("") > 0;
      p.resize(dot);
    }
  };
  // Keys a getter asked for that are not in the config: the likely intended spelling of a typo.
  std::vector<std::string> absent_but_read;
  for (const std::string& k : used)
    if (!k.empty() && !has(k)) absent_but_read.push_back(k);

  struct Unused {
    std::string file;
    int line;
    std::string key;
  };
  std::vector<Unused> unused;
  std::function<void(const toml::node&, const std::string&)> walk = [&](const toml::node& node,
                                                                        const std::string& path) {
    const bool container = node.is_table() || is_array_of_tables(node);
    if (!container) {
      if (!is_used(path)) {
        const auto it = locations_.find(path);
        unused.push_back({it != locations_.end() ? it->second.file : origin_,
                          it != locations_.end() ? it->second.line : 0, path});
      }
      return;
    }
    if (const auto* t = node.as_table()) {
      for (const auto& [k, v] : *t) walk(v, join_key(path, std::string(k.str())));
    } else {
      const auto& a = *node.as_array();
      for (std::size_t i = 0; i < a.size(); ++i) walk(*a.get(i), join_key(path, std::to_string(i)));
    }
  };
  walk(root_, "");
  std::sort(unused.begin(), unused.end(), [](const Unused& a, const Unused& b) {
    return std::tie(a.file, a.line, a.key) < std::tie(b.file, b.line, b.key);
  });

  std::vector<std::string> lines;
  for (const Unused& u : unused) {
    std::string line = ConfigLoader::format({u.file, u.line}) + ": unknown key '" + u.key + "'";
    std::string best;
    std::size_t best_distance = 3;  // suggest only close spellings
    for (const std::string& candidate : absent_but_read) {
      const std::size_t d = edit_distance(u.key, candidate);
      if (d < best_distance) best_distance = d, best = candidate;
    }
    if (!best.empty()) line += " (did you mean '" + best + "'?)";
    lines.push_back(std::move(line));
  }
  return lines;
}

void Config::require_all_used() const {
  const std::vector<std::string> lines = unused_keys();
  if (lines.empty()) return;
  std::string message;
  for (const std::string& line : lines) message += (message.empty() ? "" : "\n") + line;
  throw ConfigError(message);
}

// ---------------------------------------------------------------------------------------------------
// Output

namespace {
nlohmann::json json_of(const toml::node& node) {
  if (const auto* t = node.as_table()) {
    nlohmann::json object = nlohmann::json::object();
    for (const auto& [k, v] : *t) object[std::string(k.str())] = json_of(v);
    return object;
  }
  if (const auto* a = node.as_array()) {
    nlohmann::json array = nlohmann::json::array();
    for (const auto& e : *a) array.push_back(json_of(e));
    return array;
  }
  if (const auto* s = node.as_string()) return s->get();
  if (const auto* i = node.as_integer()) return i->get();
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* b = node.as_boolean()) return b->get();
  return inline_text(node, shortest);  // dates and times as text
}

void write_canonical(const toml::table& table, const std::string& path, std::string& out) {
  for (const auto& [k, v] : table) {
    const std::string child =
        path.empty() ? key_text(std::string(k.str())) : path + "." + key_text(std::string(k.str()));
    if (const auto* t = v.as_table(); t && !t->empty()) {
      write_canonical(*t, child, out);
    } else {
      out += child + " = " + inline_text(v, float17) + "\n";
    }
  }
}
}  // namespace

nlohmann::json Config::to_json() const { return json_of(root_); }

std::string Config::canonical() const {
  std::string out;
  write_canonical(root_, "", out);
  return out;
}

std::uint64_t Config::hash() const { return fnv1a64(canonical()); }

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace demcal::experiments
