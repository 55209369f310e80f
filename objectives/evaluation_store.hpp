#pragma once
// Every single rig run of a study, keyed by (resolved config hash, replicate seed) and journaled to
// DIR/evaluations.jsonl as soon as it finishes, so that a killed and restarted study reuses every
// finished run instead of paying for it again. Thread-safe: runs of a batch record concurrently.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "objectives/run_request.hpp"

namespace demcal::objectives {

struct RunKey {
  std::uint64_t config_hash = 0;
  std::uint64_t seed = 0;
  auto operator<=>(const RunKey&) const = default;
};

// Text form used in the journal: 16 hex digits of the config hash, ':', 16 hex digits of the seed.
std::string to_string(const RunKey& key);
RunKey parse_run_key(const std::string& text);  // throws std::invalid_argument naming the text

struct RunRecord {
  RunKey key;
  int engine_revision = 0;  // dem::kResultsRevision of the engine that ran it (1: not recorded)
  std::string rig;
  ParameterMap parameters;
  Observables observables;
  double wall_s = 0.0;
};

class EvaluationStore {
 public:
  // In memory only: caches within one process, journals nothing.
  EvaluationStore() = default;
  // Opens (creating it if needed) DIR/evaluations.jsonl and loads every complete record. A truncated
  // last line (a run killed while writing) is dropped and cut from the file; any other malformed line
  // is an error naming the file and line. Records of another engine revision (dem::kResultsRevision)
  // stay in the file but are not reused (stale()).
  explicit EvaluationStore(const std::filesystem::path& dir);

  EvaluationStore(const EvaluationStore&) = delete;
  EvaluationStore& operator=(const EvaluationStore&) = delete;

  static std::shared_ptr<EvaluationStore> in_memory();
  static std::shared_ptr<EvaluationStore> open(const std::filesystem::path& dir);

  std::optional<RunRecord> find(const RunKey& key) const;
  // Adds a record and appends it to the journal (flushed). A key already present is left unchanged.
  void insert(const RunRecord& record);

  struct Outcome {
    Observables observables;
    bool simulated = false;  // false: a stored run was reused
  };
  // The stored observables of `key`, or the result of `run` (timed, stored, journaled). Counts a hit
  // or a new run. Concurrent calls with the same key may both run; callers deduplicate a batch first.
  Outcome get_or_run(const RunKey& key, const RunRequest& request, const std::function<Observables()>& run);

  std::size_t size() const;
  std::size_t loaded() const { return loaded_; }  // records read from the journal on open
  std::size_t stale() const { return stale_; }    // records of another engine revision, not among those
  std::size_t hits() const;
  std::size_t new_runs() const;
  bool dropped_truncated_line() const { return dropped_truncated_line_; }
  const std::filesystem::path& journal_path() const { return journal_path_; }  // empty if in memory

 private:
  void append_to_journal(const RunRecord& record);

  mutable std::mutex mutex_;
  std::map<RunKey, RunRecord> records_;
  std::filesystem::path journal_path_;
  std::ofstream journal_;
  std::size_t loaded_ = 0, stale_ = 0;
  std::size_t hits_ = 0;
  std::size_t new_runs_ = 0;
  bool dropped_truncated_line_ = false;
};

// JSON line form of one record (no trailing newline) and back; exposed for tools that read journals.
std::string record_to_json_line(const RunRecord& record);
RunRecord record_from_json_line(const std::string& line);  // throws on malformed input

}  // namespace demcal::objectives
