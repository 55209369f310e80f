#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "dem/results_revision.hpp"
#include "objectives/evaluation_store.hpp"
#include "objectives/objective.hpp"

using namespace demcal::objectives;
namespace fs = std::filesystem;

namespace {

fs::path fresh_directory(const std::string& name) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("demcal-store-" + name + "-" + std::to_string(rd()));
  fs::remove_all(dir);
  return dir;
}

// A rig whose observables are analytic in the parameters plus a seed-dependent offset; counts its runs.
struct CountingRig {
  std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
  Observables operator()(const RunRequest& r) const {
    ++*calls;
    const double e = r.parameters.at("contact.e");
    const double noise = static_cast<double>(r.seed % 1000) * 1e-4;
    return {{"rebound", 200.0 * e * e + noise}, {"never", std::nan("")}};
  }
};

Study small_study(int replicates) {
  Study s;
  s.space.add({"e", "contact.e", 0.1, 0.9, std::nullopt, std::nullopt, std::nullopt});
  s.rigs = {{"drop", replicates, {}}};
  s.measurements = {{"drop", "rebound", 60.5, 0.0, ErrorKind::relative, 1.0}};
  s.seed = 7;
  return s;
}

std::vector<Eigen::VectorXd> line_of_points(int n) {
  std::vector<Eigen::VectorXd> points;
  for (int i = 0; i < n; ++i) points.push_back(Eigen::VectorXd::Constant(1, 0.2 + 0.1 * i));
  return points;
}

// The small study's first `points` points, `replicates` runs each, journaled into dir.
void run_into(const fs::path& dir, const CountingRig& rig, int replicates, int points) {
  ObjectiveOptions options;
  options.store = EvaluationStore::open(dir);
  StudyObjective objective(small_study(replicates), rig, options);
  objective.batch(line_of_points(points));
}

std::size_t count_lines(const fs::path& file) {
  std::ifstream in(file);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

}  // namespace

TEST_CASE("run keys round-trip through their text form", "[store]") {
  const RunKey key{0x0123456789abcdefull, 42};
  CHECK(to_string(key) == "0123456789abcdef:000000000000002a");
  CHECK(parse_run_key(to_string(key)) == key);
  CHECK_THROWS_AS(parse_run_key("0123"), std::invalid_argument);
  CHECK_THROWS_AS(parse_run_key("zz23456789abcdef:000000000000002a"), std::invalid_argument);
}

TEST_CASE("records keep their numbers and NaN through a JSON line", "[store]") {
  RunRecord r{{12345, 678},
              demcal::dem::kResultsRevision,
              "drop",
              {{"contact.e", 0.1 + 0.2}},
              {{"rebound", 1.0 / 3.0}, {"gone", std::nan("")}},
              0.25};
  const RunRecord back = record_from_json_line(record_to_json_line(r));
  CHECK(back.key == r.key);
  CHECK(back.rig == "drop");
  CHECK(back.parameters.at("contact.e") == 0.1 + 0.2);
  CHECK(back.observables.at("rebound") == 1.0 / 3.0);
  CHECK(std::isnan(back.observables.at("gone")));
  CHECK(back.wall_s == 0.25);
  CHECK(back.engine_revision == demcal::dem::kResultsRevision);
}

TEST_CASE("a reopened journal serves every finished run again", "[store]") {
  const fs::path dir = fresh_directory("reopen");
  CountingRig rig;
  const auto points = line_of_points(5);
  std::vector<Evaluation> first;
  {
    ObjectiveOptions options;
    options.store = EvaluationStore::open(dir);
    StudyObjective objective(small_study(3), rig, options);
    first = objective.batch(points);
    CHECK(objective.rig_runs() == 15);
    CHECK(options.store->new_runs() == 15);
  }
  CHECK(*rig.calls == 15);
  CHECK(count_lines(dir / "evaluations.jsonl") == 15);

  ObjectiveOptions options;
  options.store = EvaluationStore::open(dir);
  CHECK(options.store->loaded() == 15);
  StudyObjective objective(small_study(3), rig, options);
  const auto second = objective.batch(points);
  CHECK(*rig.calls == 15);  // nothing simulated again
  CHECK(objective.rig_runs() == 0);
  CHECK(options.store->hits() == 15);
  for (std::size_t p = 0; p < points.size(); ++p) {
    CHECK(second[p].new_runs == 0);
    CHECK(second[p].runs == 3);
    CHECK(second[p].scalar == first[p].scalar);
    CHECK(second[p].residuals == first[p].residuals);
    CHECK(second[p].observables.at("drop").at("rebound").values ==
          first[p].observables.at("drop").at("rebound").values);
    CHECK(second[p].observables.at("drop").at("never").invalid == 3);
  }
  fs::remove_all(dir);
}

TEST_CASE("runs of another engine revision are kept in the journal but run again", "[store]") {
  const fs::path dir = fresh_directory("revision");
  CountingRig rig;
  run_into(dir, rig, 2, 2);
  CHECK(*rig.calls == 4);
  // The same runs as an older engine wrote them: without the revision field (revision 1).
  const fs::path journal = dir / "evaluations.jsonl";
  std::vector<std::string> lines;
  {
    std::ifstream in(journal);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  {
    std::ofstream out(journal, std::ios::trunc);
    for (const std::string& line : lines) {
      auto j = nlohmann::json::parse(line);
      REQUIRE(j.at("engine_revision") == demcal::dem::kResultsRevision);
      j.erase("engine_revision");
      out << j.dump() << "\n";
    }
  }
  auto store = EvaluationStore::open(dir);
  CHECK(store->loaded() == 0);
  CHECK(store->stale() == 4);
  ObjectiveOptions options;
  options.store = store;
  StudyObjective objective(small_study(2), rig, options);
  objective.batch(line_of_points(2));
  CHECK(*rig.calls == 8);            // all run again by this engine
  CHECK(count_lines(journal) == 8);  // the old runs stay in the file
  auto reopened = EvaluationStore::open(dir);
  CHECK(reopened->loaded() == 4);
  CHECK(reopened->stale() == 4);
  fs::remove_all(dir);
}

TEST_CASE("a truncated last line is dropped and the journal stays appendable", "[store]") {
  const fs::path dir = fresh_directory("truncated");
  CountingRig rig;
  run_into(dir, rig, 2, 3);
  const fs::path journal = dir / "evaluations.jsonl";
  {
    std::ofstream out(journal, std::ios::app);
    out << R"({"key":"0000000000000001:0000000000000002","rig":"drop","seed":2,"param)";
  }
  {
    auto store = EvaluationStore::open(dir);
    CHECK(store->loaded() == 6);
    CHECK(store->dropped_truncated_line());
    ObjectiveOptions options;
    options.store = store;
    StudyObjective objective(small_study(2), rig, options);
    objective.batch(line_of_points(4));  // the fourth point is new
    CHECK(objective.rig_runs() == 2);
  }
  CHECK(*rig.calls == 8);
  auto store = EvaluationStore::open(dir);
  CHECK(store->loaded() == 8);
  CHECK_FALSE(store->dropped_truncated_line());
  CHECK(count_lines(journal) == 8);
  fs::remove_all(dir);
}

TEST_CASE("a malformed line before the end is an error naming the file and line", "[store]") {
  const fs::path dir = fresh_directory("malformed");
  fs::create_directories(dir);
  {
    std::ofstream out(dir / "evaluations.jsonl");
    out << "not json\n";
    out << record_to_json_line({{1, 2}, demcal::dem::kResultsRevision, "drop", {}, {{"rebound", 1.0}}, 0.0})
        << "\n";
  }
  try {
    EvaluationStore store(dir);
    FAIL("a malformed journal was accepted");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK(what.find("evaluations.jsonl") != std::string::npos);
    CHECK(what.find("line 1") != std::string::npos);
  }
  fs::remove_all(dir);
}
