// Reading a batch's manifest: JSON Lines or CSV into one FitJobOptions per
// capture, with a broken line kept as an entry that says why.
#include "ctfit/app/batch_manifest.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ctfit/app/errors.h"

namespace ctfit {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Resolve(const std::string& path, const std::string& base) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(base) / path).lexically_normal().string();
}

std::string NumberText(double v) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}

// [x, y, z] as "x,y,z", the form --light and --circle take.
std::string Triple(const json& v, const std::string& key) {
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_array() || v.size() != 3) throw UsageError(key + ": expected [x, y, z] or \"x,y,z\"");
  std::string out;
  for (const json& x : v) {
    if (!x.is_number()) throw UsageError(key + ": expected numbers");
    out += (out.empty() ? "" : ",") + NumberText(x.get<double>());
  }
  return out;
}

std::vector<std::string> Strings(const json& v, const std::string& key) {
  if (v.is_string()) return {v.get<std::string>()};
  if (!v.is_array()) throw UsageError(key + ": expected a string or a list of strings");
  std::vector<std::string> out;
  for (const json& s : v) {
    if (!s.is_string()) throw UsageError(key + ": expected strings");
    out.push_back(s.get<std::string>());
  }
  return out;
}

// "x,y,z" or "x,y,z;x,y,z" as directions, anything else as a lights file.
json LightsValue(const std::string& text) {
  json lights = json::array();
  std::stringstream in(text);
  for (std::string l; std::getline(in, l, ';');) {
    json triple = json::array();
    std::stringstream values(l);
    for (std::string x; std::getline(values, x, ',');) {
      char* end = nullptr;
      const double v = std::strtod(x.c_str(), &end);
      if (x.empty() || end == x.c_str() || *end != '\0') return text;
      triple.push_back(v);
    }
    if (triple.size() != 3) return text;
    lights.push_back(triple);
  }
  if (lights.empty()) return text;
  return lights.size() == 1 ? lights[0] : lights;
}

// "lights": a file, one [x, y, z] for all images, or one per image.
void ReadLights(const json& given, const std::string& base, FitJobOptions* job) {
  const json v = given.is_string() ? LightsValue(given.get<std::string>()) : given;
  if (v.is_string()) {
    job->lights_file = Resolve(v.get<std::string>(), base);
  } else if (v.is_array() && v.size() == 3 && v[0].is_number()) {
    job->lights = {Triple(v, "lights")};
  } else if (v.is_array()) {
    for (const json& l : v) job->lights.push_back(Triple(l, "lights"));
  } else {
    throw UsageError("lights: expected a file, [x, y, z], or a list of them");
  }
}

// "fix": {"eta": 1.5, "kd": [0.5, 0.3, 0.2]} or ["eta=1.5", ...].
std::vector<std::string> ReadFix(const json& v) {
  if (!v.is_object()) return Strings(v, "fix");
  std::vector<std::string> out;
  for (const auto& [name, value] : v.items()) {
    if (value.is_number()) {
      out.push_back(name + "=" + NumberText(value.get<double>()));
    } else if (value.is_array() && value.size() == 3) {
      out.push_back(name + "=" + Triple(value, "fix." + name));
    } else {
      throw UsageError("fix." + name + ": expected a number or [r, g, b]");
    }
  }
  return out;
}

template <typename T>
T Get(const json& v, const std::string& key) {
  try {
    return v.get<T>();
  } catch (const json::exception&) {
    throw UsageError(key + ": wrong type (" + v.dump() + ")");
  }
}

// The keys that are fit options, by their --option names with '_' for '-'.
bool ReadOption(const std::string& key, const json& v, FitJobOptions* job) {
  static const std::map<std::string, std::string FitJobOptions::*> kStrings = {
      {"model", &FitJobOptions::model},
      {"fresnel_angle", &FitJobOptions::fresnel_angle},
      {"colorspace", &FitJobOptions::colorspace},
      {"loss", &FitJobOptions::loss},
      {"pixel_footprint", &FitJobOptions::pixel_footprint},
      {"reference", &FitJobOptions::reference}};
  static const std::map<std::string, double FitJobOptions::*> kNumbers = {
      {"min_confidence", &FitJobOptions::min_confidence},
      {"saturation", &FitJobOptions::saturation},
      {"eta_prior", &FitJobOptions::eta_prior},
      {"light_sigma", &FitJobOptions::light_sigma_deg},
      {"circle_sigma", &FitJobOptions::circle_sigma_px},
      {"loss_scale", &FitJobOptions::loss_scale}};
  static const std::map<std::string, bool FitJobOptions::*> kFlags = {
      {"detect_each", &FitJobOptions::detect_each},
      {"colored_specular", &FitJobOptions::colored_specular},
      {"fit_light", &FitJobOptions::fit_light},
      {"free_eta", &FitJobOptions::free_eta},
      {"full_resolution", &FitJobOptions::full_resolution}};
  static const std::map<std::string, int FitJobOptions::*> kIntegers = {
      {"sphere", &FitJobOptions::sphere},
      {"max_iterations", &FitJobOptions::max_iterations},
      {"threads", &FitJobOptions::threads}};  // a batch sets its own
  if (auto s = kStrings.find(key); s != kStrings.end()) {
    job->*(s->second) = Get<std::string>(v, key);
  } else if (auto n = kNumbers.find(key); n != kNumbers.end()) {
    job->*(n->second) = Get<double>(v, key);
  } else if (auto f = kFlags.find(key); f != kFlags.end()) {
    job->*(f->second) = Get<bool>(v, key);
  } else if (auto i = kIntegers.find(key); i != kIntegers.end()) {
    job->*(i->second) = Get<int>(v, key);
  } else {
    return false;
  }
  return true;
}

}  // namespace

FitJobOptions JobFromManifestObject(const json& object, const std::string& base) {
  if (!object.is_object()) throw UsageError("expected a JSON object, one capture per line");
  FitJobOptions job;
  for (const auto& [key, v] : object.items()) {
    if (key == "images") {
      for (const std::string& image : Strings(v, key)) job.images.push_back(Resolve(image, base));
    } else if (key == "lights") {
      ReadLights(v, base, &job);
    } else if (key == "intensities") {
      job.intensities_file = Resolve(Get<std::string>(v, key), base);
    } else if (key == "dataset") {
      job.dataset = Resolve(Get<std::string>(v, key), base);
    } else if (key == "circle") {
      job.circle = Triple(v, key);
    } else if (key == "mask") {
      job.mask = Resolve(Get<std::string>(v, key), base);
    } else if (key == "fix") {
      job.fix = ReadFix(v);
    } else if (key != "output" && !ReadOption(key, v, &job)) {
      throw UsageError("unknown key '" + key +
                       "' (images, lights, intensities, dataset, circle, mask, fix, output, or a "
                       "fit option such as model)");
    }
  }
  return job;
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted && c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
      cells.back() += '"';
      ++k;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.emplace_back();
    } else if (c != '\r' || quoted) {
      cells.back() += c;
    }
  }
  return cells;
}

namespace {

std::vector<std::string> SplitOn(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, separator);)
    if (!part.empty()) parts.push_back(part);
  return parts;
}

// A CSV cell as the JSON value the same key takes in JSON Lines.
json CsvValue(const std::string& key, const std::string& cell) {
  if (key == "images" || key == "fix") return SplitOn(cell, ';');
  if (key == "lights") return LightsValue(cell);
  if (cell == "true" || cell == "false") return cell == "true";
  if (key == "output" || key == "circle") return cell;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() && *end == '\0') {
    if (cell.find_first_of(".eE") == std::string::npos) return int(v);
    return v;
  }
  return cell;
}

// The output name: "output" (without .json), else the first image's or the
// dataset folder's stem.
std::string EntryName(const json& object, const FitJobOptions& job) {
  std::string name;
  if (object.contains("output")) {
    const json& o = object["output"];
    name = o.is_string() ? o.get<std::string>() : o.dump();
    if (fs::path(name).extension() == ".json") name = fs::path(name).stem().string();
    if (name.empty() || name.find('/') != std::string::npos || name[0] == '.')
      throw UsageError("output: '" + name + "' is not a file name in the output folder");
    return name;
  }
  if (!job.images.empty()) return fs::path(job.images.front()).stem().string();
  fs::path folder = fs::path(job.dataset).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();
  return folder.filename().string();
}

bool IsCsv(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".csv";
}

}  // namespace

std::vector<BatchEntry> ReadManifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot read the manifest");
  const std::string base = fs::path(path).parent_path().string();
  const bool csv = IsCsv(path);
  std::vector<std::string> header;
  std::vector<BatchEntry> entries;
  std::map<std::string, int> names;  // name -> the line that has it
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    if (csv && header.empty()) {
      header = SplitCsvLine(line);
      continue;
    }
    BatchEntry entry;
    entry.line = number;
    try {
      json object = json::object();
      if (csv) {
        const std::vector<std::string> cells = SplitCsvLine(line);
        if (cells.size() > header.size())
          throw UsageError("more cells than the header has columns");
        for (size_t k = 0; k < cells.size(); ++k)
          if (!cells[k].empty()) object[header[k]] = CsvValue(header[k], cells[k]);
      } else {
        object = json::parse(line);
      }
      entry.job = JobFromManifestObject(object, base);
      if (entry.job.images.empty() && entry.job.dataset.empty())
        throw UsageError("no capture: give \"images\" or \"dataset\"");
      entry.name = EntryName(object, entry.job);
      if (const auto used = names.find(entry.name); used != names.end())
        throw UsageError("output name '" + entry.name + "' is also line " +
                         std::to_string(used->second) + "'s");
      names[entry.name] = number;
    } catch (const std::exception& e) {
      entry.error = path + ":" + std::to_string(number) + ": " + e.what();
    }
    entries.push_back(entry);
  }
  return entries;
}

}  // namespace ctfit
