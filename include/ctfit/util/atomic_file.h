#pragma once
// Outputs appear whole or not at all: write to a temporary file in the target
// folder, then rename(2) it over the target (atomic within one filesystem).

#include <string>
#include <vector>

namespace ctfit {

// A temporary file created (empty, exclusively) beside `path`, named
// ".STEM.XXXXXX.EXT" so writers that pick a format by extension still work.
// Removes the file on destruction unless Commit() succeeded.
class TemporaryFile {
 public:
  explicit TemporaryFile(const std::string& target_path);
  ~TemporaryFile();
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  const std::string& path() const { return temp_path_; }
  // Renames the temporary file to the target. Throws std::runtime_error.
  void Commit();

 private:
  std::string target_path_;
  std::string temp_path_;
  bool committed_ = false;
};

// Writes `text` to `path` atomically. Throws std::runtime_error "PATH: why".
void WriteTextFileAtomically(const std::string& path, const std::string& text);

// Throws std::runtime_error "PATH: why" unless `path` can be written: its
// folder exists and is writable, and it is not a directory. Commands call it
// before any work, so a bad output fails at once rather than after a fit.
void CheckOutputPath(const std::string& path);

// Throws std::invalid_argument if `output` names the same file as any input
// (ctfit never overwrites an input).
void CheckOutputIsNotAnInput(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace ctfit
