// `ctfit batch` end to end through the real binary: captures it rendered,
// resumption by file times, and failures recorded without stopping the rest.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../support/run_command.h"

namespace {
namespace fs = std::filesystem;
using ctfit::testing::RunCtfit;
using nlohmann::json;

fs::path Dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("ctfit_batch_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A small sphere of a known material under `light`, as a camera sees it.
fs::path Render(const fs::path& dir, const std::string& name, const std::string& light, double m) {
  const fs::path image = dir / (name + ".exr");
  const auto r = RunCtfit("render -q -o " + image.string() + " --m " + std::to_string(m) +
                          " --eta 1.6 --ks 0.4 --kd 0.5,0.35,0.2 --light " + light +
                          " --size 96x96 --circle 48,48,40");
  EXPECT_EQ(r.code, 0) << r.output;
  return image;
}

std::string Line(const fs::path& image, const std::string& light, const std::string& output) {
  return json{
      {"images", {image.string()}}, {"lights", light}, {"circle", {48, 48, 40}}, {"output", output}}
      .dump();
}

void Write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::vector<json> Summary(const fs::path& out) {
  std::ifstream in(out / "summary.jsonl");
  std::vector<json> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(json::parse(line));
  return rows;
}

int CsvRows(const fs::path& out) {
  std::ifstream in(out / "summary.csv");
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  return rows - 1;  // the header
}

TEST(CliBatch, SkipsUpToDateCapturesAndRefitsOneWhoseImageChanged) {
  const fs::path d = Dir("resume");
  const fs::path a = Render(d, "a", "-0.4,0.3,1", 0.2);
  const fs::path b = Render(d, "b", "0.3,0.2,1", 0.35);
  // The lights as a file beside the manifest: a relative path.
  Write(d / "b.lights", "0.3 0.2 1\n");
  const std::string line_b =
      json{{"images", {"b.exr"}}, {"lights", "b.lights"}, {"circle", "48,48,40"}}.dump();
  Write(d / "m.jsonl", Line(a, "-0.4,0.3,1", "first") + "\n" + line_b + "\n");
  const fs::path out = d / "out";
  const auto first = RunCtfit("batch " + (d / "m.jsonl").string() + " -o " + out.string());
  ASSERT_EQ(first.code, 0) << first.output;
  auto rows = Summary(out);
  ASSERT_EQ(rows.size(), 2u);
  for (const json& row : rows) EXPECT_EQ(row["status"], "fitted") << row.dump();
  EXPECT_EQ(CsvRows(out), 2);
  ASSERT_TRUE(fs::exists(out / "first.json"));
  ASSERT_TRUE(fs::exists(out / "b.json"));
  EXPECT_NEAR(rows[1]["parameters"]["m"].get<double>(), 0.35, 0.01);
  const auto written = fs::last_write_time(out / "first.json");

  const auto again = RunCtfit("batch -q " + (d / "m.jsonl").string() + " -o " + out.string());
  ASSERT_EQ(again.code, 0) << again.output;
  rows = Summary(out);
  for (const json& row : rows) EXPECT_EQ(row["status"], "skipped") << row.dump();
  // A skipped capture keeps its numbers in the summary.
  EXPECT_NEAR(rows[1]["parameters"]["m"].get<double>(), 0.35, 0.01);
  EXPECT_EQ(fs::last_write_time(out / "first.json"), written);

  // b's lights file changes after its output: b is fitted again, a is not.
  Write(d / "b.lights", "0.3 0.2 1.0\n");
  fs::last_write_time(d / "b.lights",
                      fs::last_write_time(out / "b.json") + std::chrono::seconds(1));
  const auto third = RunCtfit("batch -q " + (d / "m.jsonl").string() + " -o " + out.string());
  ASSERT_EQ(third.code, 0) << third.output;
  rows = Summary(out);
  EXPECT_EQ(rows[0]["status"], "skipped");
  EXPECT_EQ(rows[1]["status"], "fitted");
}

// A DiLiGenT-layout folder: its lists are inputs too, so a changed light
// list refits the capture and an untouched folder is skipped.
TEST(CliBatch, ResumesADatasetFolderByItsImagesAndLists) {
  const fs::path d = Dir("dataset");
  const fs::path ds = d / "ball";
  fs::create_directories(ds);
  Render(ds, "a", "-0.4,0.3,1", 0.3);
  Render(ds, "b", "0.3,0.2,1", 0.3);
  Write(ds / "filenames.txt", "a.exr\nb.exr\n");
  Write(ds / "light_directions.txt", "-0.4 0.3 1\n0.3 0.2 1\n");
  Write(d / "m.jsonl",
        json{{"dataset", "ball"}, {"circle", "48,48,40"}, {"output", "ball"}}.dump() + "\n");
  const fs::path out = d / "out";
  const std::string batch = "batch -q " + (d / "m.jsonl").string() + " -o " + out.string();
  const auto first = RunCtfit(batch);
  ASSERT_EQ(first.code, 0) << first.output;
  ASSERT_EQ(Summary(out).size(), 1u);
  EXPECT_EQ(Summary(out)[0]["status"], "fitted") << Summary(out)[0].dump();
  EXPECT_NEAR(Summary(out)[0]["parameters"]["m"].get<double>(), 0.3, 0.01);
  ASSERT_EQ(RunCtfit(batch).code, 0);
  EXPECT_EQ(Summary(out)[0]["status"], "skipped");
  fs::last_write_time(ds / "light_directions.txt",
                      fs::last_write_time(out / "ball.json") + std::chrono::seconds(1));
  ASSERT_EQ(RunCtfit(batch).code, 0);
  EXPECT_EQ(Summary(out)[0]["status"], "fitted");
}

TEST(CliBatch, RecordsABrokenLineAndAMissingFileAndFitsTheRest) {
  const fs::path d = Dir("failures");
  const fs::path a = Render(d, "a", "-0.4,0.3,1", 0.25);
  Write(d / "m.jsonl",
        Line(a, "-0.4,0.3,1", "good") + "\n" + "{\"images\": [\"x.exr\"], \"lights\": \n" +
            Line(d / "missing.exr", "0,0,1", "gone") + "\n" + Line(a, "-0.4,0.3,1", "also") + "\n");
  const fs::path out = d / "out";
  const auto r = RunCtfit("batch " + (d / "m.jsonl").string() + " -o " + out.string() + " -j 2");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("missing.exr"), std::string::npos) << r.output;
  const auto rows = Summary(out);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0]["status"], "fitted");
  EXPECT_EQ(rows[1]["status"], "failed");
  EXPECT_EQ(rows[1]["exit_code"], 2);
  EXPECT_NE(rows[1]["error"].get<std::string>().find("m.jsonl:2:"), std::string::npos);
  EXPECT_EQ(rows[2]["status"], "failed");
  EXPECT_EQ(rows[2]["exit_code"], 3);
  EXPECT_NE(rows[2]["error"].get<std::string>().find("missing.exr"), std::string::npos);
  EXPECT_EQ(rows[3]["status"], "fitted");
  EXPECT_TRUE(fs::exists(out / "good.json"));
  EXPECT_TRUE(fs::exists(out / "also.json"));
  EXPECT_FALSE(fs::exists(out / "gone.json"));
  EXPECT_EQ(CsvRows(out), 4);
}

TEST(CliBatch, CsvManifestGivesTheSameMaterialAsJsonLines) {
  const fs::path d = Dir("csv");
  const fs::path a = Render(d, "a", "-0.4,0.3,1", 0.3);
  Write(d / "m.jsonl", Line(a, "-0.4,0.3,1", "a") + "\n");
  Write(d / "m.csv",
        "images,lights,circle,fix,output\n" + a.string() +
            ",\"-0.4,0.3,1\",\"48,48,40\",eta=1.6,a\n");
  Write(d / "j.jsonl",
        json{{"images", {a.string()}},
             {"lights", {-0.4, 0.3, 1}},
             {"circle", {48, 48, 40}},
             {"fix", {{"eta", 1.6}}}}
                .dump() +
            "\n");
  const auto csv = RunCtfit("batch -q " + (d / "m.csv").string() + " -o " + (d / "c").string());
  ASSERT_EQ(csv.code, 0) << csv.output;
  const auto jl = RunCtfit("batch -q " + (d / "j.jsonl").string() + " -o " + (d / "j").string());
  ASSERT_EQ(jl.code, 0) << jl.output;
  std::ifstream c(d / "c" / "a.json"), j(d / "j" / "a.json");
  const json from_csv = json::parse(c), from_json = json::parse(j);
  EXPECT_EQ(from_csv["parameters"], from_json["parameters"]);
  EXPECT_EQ(from_csv["fixed"], json({"eta"}));
}

}  // namespace
