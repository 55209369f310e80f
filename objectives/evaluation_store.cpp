#include "objectives/evaluation_store.hpp"

#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "dem/results_revision.hpp"

namespace demcal::objectives {

namespace {

std::string hex16(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

std::uint64_t parse_hex16(const std::string& text, const std::string& whole) {
  if (text.size() != 16 || text.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    throw std::invalid_argument("run key '" + whole + "': expected 16 hex digits, got '" + text + "'");
  return std::stoull(text, nullptr, 16);
}

// JSON has no NaN; an unmeasurable observable is written as null and read back as NaN.
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

double number_from(const nlohmann::json& j) {
  if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
  return j.get<double>();
}

std::map<std::string, double> map_from(const nlohmann::json& j, const char* field) {
  if (!j.is_object()) throw std::invalid_argument(std::string("field '") + field + "' is not an object");
  std::map<std::string, double> m;
  for (auto it = j.begin(); it != j.end(); ++it) m[it.key()] = number_from(it.value());
  return m;
}

}  // namespace

std::string to_string(const RunKey& key) { return hex16(key.config_hash) + ":" + hex16(key.seed); }

RunKey parse_run_key(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw std::invalid_argument("run key '" + text + "': expected <config hash>:<seed> in hex");
  return RunKey{parse_hex16(text.substr(0, colon), text), parse_hex16(text.substr(colon + 1), text)};
}

std::string record_to_json_line(const RunRecord& record) {
  nlohmann::json j;
  j["key"] = to_string(record.key);
  j["rig"] = record.rig;
  j["seed"] = record.key.seed;
  nlohmann::json parameters = nlohmann::json::object();
  for (const auto& [k, v] : record.parameters) parameters[k] = number_or_null(v);
  j["parameters"] = parameters;
  nlohmann::json observables = nlohmann::json::object();
  for (const auto& [k, v] : record.observables) observables[k] = number_or_null(v);
  j["observables"] = observables;
  j["wall_s"] = record.wall_s;
  j["engine_revision"] = record.engine_revision;
  return j.dump();
}

RunRecord record_from_json_line(const std::string& line) {
  const auto j = nlohmann::json::parse(line);  // throws nlohmann::json::parse_error
  if (!j.is_object()) throw std::invalid_argument("expected a JSON object");
  for (const char* field : {"key", "rig", "seed", "parameters", "observables"})
    if (!j.contains(field)) throw std::invalid_argument(std::string("missing field '") + field + "'");
  RunRecord r;
  r.key = parse_run_key(j.at("key").get<std::string>());
  if (j.at("seed").get<std::uint64_t>() != r.key.seed)
    throw std::invalid_argument("field 'seed' disagrees with the seed in 'key'");
  r.rig = j.at("rig").get<std::string>();
  r.parameters = map_from(j.at("parameters"), "parameters");
  r.observables = map_from(j.at("observables"), "observables");
  r.wall_s = j.contains("wall_s") ? number_from(j.at("wall_s")) : 0.0;
  r.engine_revision = j.contains("engine_revision") ? j.at("engine_revision").get<int>() : 1;
  return r;
}

EvaluationStore::EvaluationStore(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("evaluation store: cannot create directory '" + dir.string() +
                             "': " + ec.message());
  journal_path_ = dir / "evaluations.jsonl";

  std::string text;
  if (std::filesystem::exists(journal_path_)) {
    std::ifstream in(journal_path_, std::ios::binary);
    if (!in) throw std::runtime_error("evaluation store: cannot read '" + journal_path_.string() + "'");
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }

  std::size_t pos = 0, line_number = 0, good_end = 0;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    const bool last = nl == std::string::npos || nl + 1 >= text.size();
    const auto end = nl == std::string::npos ? text.size() : nl;
    const std::string line = text.substr(pos, end - pos);
    ++line_number;
    if (line.find_first_not_of(" \t\r") != std::string::npos) {
      try {
        auto record = record_from_json_line(line);
        if (record.engine_revision == dem::kResultsRevision)
          records_.emplace(record.key, std::move(record));
        else
          ++stale_;
      } catch (const std::exception& e) {
        if (!last)
          throw std::runtime_error("evaluation store '" + journal_path_.string() + "', line " +
                                   std::to_string(line_number) + ": malformed record (" + e.what() + ")");
        dropped_truncated_line_ = true;
        break;
      }
    }
    pos = end + 1;
    good_end = std::min(pos, text.size());
  }
  loaded_ = records_.size();

  // Cut the partial line so that the next record starts on a line of its own; a complete last record
  // that only lacks its newline gets one.
  if (dropped_truncated_line_) std::filesystem::resize_file(journal_path_, good_end);
  journal_.open(journal_path_, std::ios::app | std::ios::binary);
  if (!journal_)
    throw std::runtime_error("evaluation store: cannot append to '" + journal_path_.string() + "'");
  if (!dropped_truncated_line_ && !text.empty() && text.back() != '\n') journal_ << '\n' << std::flush;
}

std::shared_ptr<EvaluationStore> EvaluationStore::in_memory() { return std::make_shared<EvaluationStore>(); }

std::shared_ptr<EvaluationStore> EvaluationStore::open(const std::filesystem::path& dir) {
  return std::make_shared<EvaluationStore>(dir);
}

std::optional<RunRecord> EvaluationStore::find(const RunKey& key) const {
  std::lock_guard lock(mutex_);
  auto it = records_.find(key);
  if (it == records_.end()) return std::nullopt;
  return it->second;
}

void EvaluationStore::append_to_journal(const RunRecord& record) {
  if (journal_path_.empty()) return;
  journal_ << record_to_json_line(record) << '\n';
  journal_.flush();
  if (!journal_)
    throw std::runtime_error("evaluation store: writing '" + journal_path_.string() + "' failed");
}

void EvaluationStore::insert(const RunRecord& record) {
  std::lock_guard lock(mutex_);
  if (records_.emplace(record.key, record).second) append_to_journal(record);
}

EvaluationStore::Outcome EvaluationStore::get_or_run(const RunKey& key, const RunRequest& request,
                                                     const std::function<Observables()>& run) {
  {
    std::lock_guard lock(mutex_);
    auto it = records_.find(key);
    if (it != records_.end()) {
      ++hits_;
      return {it->second.observables, false};
    }
  }
  const auto start = std::chrono::steady_clock::now();
  RunRecord record{key, dem::kResultsRevision, request.rig, request.parameters, run(), 0.0};
  record.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::lock_guard lock(mutex_);
  ++new_runs_;
  if (records_.emplace(key, record).second) append_to_journal(record);
  return {std::move(record.observables), true};
}

std::size_t EvaluationStore::size() const {
  std::lock_guard lock(mutex_);
  return records_.size();
}

std::size_t EvaluationStore::hits() const {
  std::lock_guard lock(mutex_);
  return hits_;
}

std::size_t EvaluationStore::new_runs() const {
  std::lock_guard lock(mutex_);
  return new_runs_;
}

}  // namespace demcal::objectives
