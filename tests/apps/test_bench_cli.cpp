// The bench scenes through the command line: they must set up and run at their default sizes (a scene
// that fails its own domain check reports no rate at all).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

nlohmann::json run_bench(const std::string& args, const std::string& name) {
  const auto out = std::filesystem::temp_directory_path() / ("demcal-test-bench-" + name + ".json");
  std::filesystem::remove(out);
  const std::string cmd = std::string(DEMCAL_BINARY_DIR) + "/demcal bench " + args + " --json " +
                          out.string() + " > /dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(out);
  REQUIRE(in.good());
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("bench clumps: 300 stem pieces of about 50 spheres fit the scene and run") {
  const auto j = run_bench("clumps --steps 20", "clumps");
  CHECK(j.at("pieces").get<int>() == 300);
  CHECK(j.at("members_per_piece").get<double>() == Approx(50).margin(15));
  CHECK(j.at("sphere_steps_per_s").get<double>() > 0);
}

TEST_CASE("bench settle: the deck's spheres start inside the box, above the floor") {
  const auto j = run_bench("settle --spheres 2000 --steps 20", "settle");
  CHECK(j.at("threads").get<int>() == 1);
  CHECK(j.at("final_com_height_mm").get<double>() > 5);
  CHECK(j.at("final_com_height_mm").get<double>() < 115);
}

TEST_CASE("bench cores: five positive one-way latencies between two distinct CPUs, the median reported") {
  const auto j = run_bench("cores", "cores");
  const auto cpus = j.at("cpus").get<std::vector<int>>();
  REQUIRE(cpus.size() == 2);
  CHECK(cpus[0] != cpus[1]);
  auto batches = j.at("one_way_ns_batches").get<std::vector<double>>();
  REQUIRE(batches.size() == 5);
  for (const double ns : batches) CHECK(ns > 0);
  std::sort(batches.begin(), batches.end());
  CHECK(j.at("one_way_ns").get<double>() == batches[2]);
}
