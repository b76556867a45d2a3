// Hostile input through the real binary: each case must end with its exit
// code, one error line naming the file or option, and no output file.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {
namespace fs = std::filesystem;

struct Outcome {
  int code;
  std::string output;
};

Outcome Ctfit(const std::string& args) {
  FILE* pipe = popen((std::string(CTFIT_BINARY) + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

fs::path Dir() {
  const fs::path d = fs::temp_directory_path() / ("ctfit_bad_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void Truncate(const fs::path& from, const fs::path& to, size_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string data(bytes, '\0');
  in.read(data.data(), std::streamsize(bytes));
  std::ofstream(to, std::ios::binary).write(data.data(), in.gcount());
}

class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    d_ = Dir();
    for (const char* name : {"ok.png", "ok.exr", "ok.jpg"}) {
      ASSERT_EQ(Ctfit("render -o " + (d_ / name).string() + " --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --size 96").code, 0);
    }
    Truncate(d_ / "ok.png", d_ / "trunc.png", 300);
    Truncate(d_ / "ok.jpg", d_ / "trunc.jpg", 600);
    Truncate(d_ / "ok.exr", d_ / "trunc.exr", 2000);
    std::ofstream(d_ / "empty.png");
    std::ofstream(d_ / "text.png") << "not a picture\n";
    fs::create_directories(d_ / "folder.png");
    std::ofstream(d_ / "bad.json") << "{\"parameters\": {\"m\": 0.3, \"eta\": \"glass\"}}";
    std::ofstream(d_ / "broken.json") << "{\"parameters\": ";
    std::ofstream(d_ / "negative.json") << "{\"parameters\": {\"m\": 0.3, \"eta\": 1.5, \"ks\": -1, \"kd\": 0.5}}";
    std::ofstream(d_ / "two.txt") << "0 0 1\n0 0.1 1\n";
    std::ofstream(d_ / "word.txt") << "0 zero 1\n";
  }
  static fs::path d_;
};
fs::path BadInput::d_;

struct Case {
  std::string args;      // with {d} for the folder
  int code;
  std::string mentions;  // the error line must contain this
};

TEST_F(BadInput, EachFailsCleanlyWithItsExitCodeAndNoOutput) {
  const std::string out = " -o {d}/out.json";
  const Case cases[] = {
      {"fit {d}/missing.png --light 0,0,1" + out, 3, "missing.png: no such file"},
      {"fit {d}/folder.png --light 0,0,1" + out, 3, "folder.png: is a directory"},
      {"fit {d}/empty.png --light 0,0,1" + out, 3, "empty.png"},
      {"fit {d}/text.png --light 0,0,1" + out, 3, "text.png"},
      {"fit {d}/trunc.png --light 0,0,1" + out, 3, "trunc.png"},
      {"fit {d}/trunc.jpg --light 0,0,1" + out, 3, "trunc.jpg"},
      {"fit {d}/trunc.exr --light 0,0,1" + out, 3, "trunc.exr"},
      {"fit {d}/ok.png --light 0,0,0" + out, 2, "--light"},
      {"fit {d}/ok.png --light nan,0,1" + out, 2, "--light"},
      {"fit {d}/ok.png --light 0,0,-1" + out, 2, "--light"},
      {"fit {d}/ok.png --light 1,2" + out, 2, "--light"},
      {"fit {d}/ok.png --light 0,0,1 --circle 48,48,-3" + out, 2, "--circle"},
      {"fit {d}/ok.png --light 0,0,1 --circle 48,48" + out, 2, "--circle"},
      {"fit {d}/ok.png --light 0,0,1 --fix m=abc" + out, 2, "--fix m"},
      {"fit {d}/ok.png --light 0,0,1 --fix eta=0.5" + out, 2, "--fix eta"},
      {"fit {d}/ok.png --light 0,0,1 --fix shine=1" + out, 2, "shine"},
      {"fit {d}/ok.png --light 0,0,1 --max-iterations -4" + out, 2, "max-iterations"},
      {"fit {d}/ok.png --lights {d}/two.txt" + out, 3, "two.txt: 2 light directions for 1 images"},
      {"fit {d}/ok.png --lights {d}/word.txt" + out, 3, "word.txt:1"},
      {"fit {d}/ok.png --light 0,0,1 --circle 5000,5000,10" + out, 4, "ok.png"},
      {"fit {d}/ok.png --light 0,0,1 -o {d}/ok.png", 2, "refusing to overwrite"},
      {"fit {d}/ok.png --light 0,0,1 -o {d}/nowhere/out.json", 3, "does not exist"},
      {"render --material {d}/bad.json -o {d}/out.png", 3, "bad.json: parameters.eta is not a number"},
      {"render --material {d}/broken.json -o {d}/out.png", 3, "broken.json: not valid JSON"},
      {"render --material {d}/negative.json -o {d}/out.png", 3, "negative.json: ks"},
      {"render --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --size 0 -o {d}/out.png", 2, "--size"},
      {"render --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 --size 100000x100000 -o {d}/out.png", 2, "size"},
      {"render --m 0.3 --eta 1.5 --ks 0.3 --kd 0.5 -o {d}/out.bmpx", 2, "out.bmpx"},
      {"render --m -1 --eta 1.5 --ks 0.3 --kd 0.5 -o {d}/out.png", 2, "m = -1"},
      {"detect {d}/text.png -o {d}/out.json", 3, "text.png"},
      {"bogus", 2, "subcommand"},
  };
  for (const Case& c : cases) {
    std::string args = c.args;
    for (size_t at; (at = args.find("{d}")) != std::string::npos;) args.replace(at, 3, d_.string());
    fs::remove(d_ / "out.json");
    fs::remove(d_ / "out.png");
    const Outcome r = Ctfit(args);
    EXPECT_EQ(r.code, c.code) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.mentions), std::string::npos) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(d_ / "out.json")) << args;
    EXPECT_FALSE(fs::exists(d_ / "out.png")) << args;
    EXPECT_TRUE(fs::exists(d_ / "ok.png"));
  }
  // No temporary files left behind by any of them.
  for (const auto& e : fs::directory_iterator(d_)) {
    EXPECT_NE(e.path().filename().string().rfind(".out.", 0), 0u) << e.path();
  }
}

}  // namespace
