#pragma once
// A batch's manifest: one capture per line, as JSON Lines
//   {"images": ["a.png", "b.png"], "lights": [[0,0,1], [1,0,1]], "output": "gold"}
//   {"dataset": "ballPNG", "fix": {"eta": 1.5}}
// ("lights" also "x,y,z", or a lights file),
// or CSV with a header row naming the same keys (images separated by ';',
// lights "x,y,z;x,y,z" or a file, fix "eta=1.5;kd=0.5,0.3,0.2").
// Relative paths are relative to the manifest's folder.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ctfit/app/fit_job.h"

namespace ctfit {

// One capture of a manifest.
struct BatchEntry {
  int line = 0;      // 1-based line of the manifest (the header is CSV's line 1)
  std::string name;  // output name: DIR/NAME.json
  FitJobOptions job;
  // Why this line cannot be run ("MANIFEST:LINE: ..."); empty: it can.
  std::string error;
};

// The entries of the manifest at `path`: every non-blank line gives one, a
// broken line one whose `error` says why (the rest still run). Names are the
// "output" key, else the first image's or the dataset folder's stem; a name
// used twice is an error on its later line. Throws FileError if the manifest
// cannot be read.
std::vector<BatchEntry> ReadManifest(const std::string& path);

// One manifest line's capture and options from its JSON object (the Python
// module's keyword arguments take the same form); throws UsageError naming
// the key. `base` is the folder relative paths are taken from.
FitJobOptions JobFromManifestObject(const nlohmann::json& object, const std::string& base);

// A CSV line split into its cells (RFC 4180 double quotes).
std::vector<std::string> SplitCsvLine(const std::string& line);

}  // namespace ctfit
