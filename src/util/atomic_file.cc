// Outputs written to a temporary file and renamed, so that no reader sees a
// half-written file (atomic_file.h).
#include "ctfit/util/atomic_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace ctfit {
namespace fs = std::filesystem;

namespace {
// The process's umask. Linux reports it in /proc/self/status; elsewhere it
// can only be read by setting it, which is brief and restores it at once.
mode_t CurrentUmask() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("Umask:", 0) == 0) return mode_t(std::strtoul(line.c_str() + 6, nullptr, 8));
  }
  const mode_t mask = umask(0);
  umask(mask);
  return mask;
}

// The mode a published file gets: an overwritten file keeps its own, a new
// one the ordinary 0666 less the umask. mkstemps creates 0600 and rename
// keeps that, which would make every output private.
mode_t PublishedMode(const std::string& target_path) {
  struct stat existing;
  if (stat(target_path.c_str(), &existing) == 0 && S_ISREG(existing.st_mode)) {
    return existing.st_mode & 07777;
  }
  return 0666 & ~CurrentUmask();
}
}  // namespace

TemporaryFile::TemporaryFile(const std::string& target_path) : target_path_(target_path) {
  const fs::path target(target_path);
  if (target.filename().empty()) {
    throw std::runtime_error(target_path + ": not a file name");
  }
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw std::runtime_error(target_path + ": folder " + folder.string() + " does not exist");
  }
  if (fs::is_directory(target, ec)) {
    throw std::runtime_error(target_path + ": is a directory");
  }
  // Renaming over a device or pipe (/dev/null, /dev/stdout) would replace it
  // with a regular file; such targets are written in place by the callers
  // that can (WriteTextFileAtomically) and refused by the others.
  if (fs::exists(target, ec) && !fs::is_regular_file(target, ec)) {
    throw std::runtime_error(target_path + ": is not a regular file");
  }
  const std::string ext = target.extension().string();
  std::string name = (folder / ("." + target.stem().string() + ".XXXXXX" + ext)).string();
  std::vector<char> buf(name.begin(), name.end());
  buf.push_back('\0');
  const int fd = mkstemps(buf.data(), static_cast<int>(ext.size()));
  if (fd < 0) {
    throw std::runtime_error(target_path + ": cannot create a file in " + folder.string() + " (" +
                             std::strerror(errno) + ")");
  }
  close(fd);
  temp_path_ = buf.data();
}

TemporaryFile::~TemporaryFile() {
  if (!committed_ && !temp_path_.empty()) {
    std::remove(temp_path_.c_str());
  }
}

void TemporaryFile::Commit() {
  if (chmod(temp_path_.c_str(), PublishedMode(target_path_)) != 0) {
    throw std::runtime_error(target_path_ + ": cannot set its mode (" + std::strerror(errno) + ")");
  }
  if (std::rename(temp_path_.c_str(), target_path_.c_str()) != 0) {
    throw std::runtime_error(target_path_ + ": cannot write (" + std::strerror(errno) + ")");
  }
  committed_ = true;
}

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec) && !fs::is_directory(path, ec)) {
    // A device or pipe (/dev/stdout, /dev/null): there is no file to
    // replace, so write straight into it.
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(path + ": write failed");
    return;
  }
  TemporaryFile temp(path);
  {
    std::ofstream out(temp.path(), std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      throw std::runtime_error(path + ": write failed");
    }
  }
  temp.Commit();
}

void CheckOutputPath(const std::string& path) {
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (target.filename().empty()) throw std::runtime_error(path + ": not a file name");
  if (!fs::is_directory(folder, ec)) {
    throw std::runtime_error(path + ": folder " + folder.string() + " does not exist");
  }
  if (fs::is_directory(target, ec)) throw std::runtime_error(path + ": is a directory");
  if (fs::exists(target, ec) && !fs::is_regular_file(target, ec)) {
    if (access(path.c_str(), W_OK) != 0) throw std::runtime_error(path + ": cannot be written");
    return;  // a device such as /dev/stdout
  }
  if (access(folder.c_str(), W_OK) != 0) {
    throw std::runtime_error(path + ": folder " + folder.string() + " is not writable");
  }
}

void CheckOutputIsNotAnInput(const std::string& output, const std::vector<std::string>& inputs) {
  std::error_code ec;
  for (const std::string& input : inputs) {
    if (fs::exists(output, ec) && fs::equivalent(output, input, ec)) {
      throw std::invalid_argument(output + ": is an input; refusing to overwrite it");
    }
    if (fs::weakly_canonical(output, ec) == fs::weakly_canonical(input, ec)) {
      throw std::invalid_argument(output + ": is an input; refusing to overwrite it");
    }
  }
}

}  // namespace ctfit
