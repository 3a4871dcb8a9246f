#include "scenarios/report/output_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "common/error.h"

namespace tstsim::scenarios {
namespace fs = std::filesystem;

namespace {

std::string located(const std::string& option, const std::string& path) {
  return option.empty() ? path : option + " " + path;
}

// Creates (or truncates) `path` and writes `text`; false with errno's message in `why`.
bool write_whole(const std::string& path, const std::string& text, std::string& why) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    why = std::strerror(errno);
    return false;
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      why = n < 0 ? std::strerror(errno) : "no space written";
      ::close(fd);
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    why = std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace

void prepare_output_dir(const std::string& dir, const std::string& option) {
  if (dir.empty()) throw InputError(option, "expected a folder, got an empty path");
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError(located(option, dir),
                     "is a file, not a folder (expected a folder for the outputs)");
  if (!fs::exists(st)) {
    fs::create_directories(dir, ec);
    if (ec) throw InputError(located(option, dir), "cannot create the folder: " + ec.message());
  }
  check_output_file((fs::path(dir) / ".tstsim-write-test").string(), option);
}

void check_output_file(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError(option, "expected a file path, got an empty path");
  const std::string tmp = path + ".tmp";
  std::error_code ec;
  for (const std::string& p : {path, tmp}) {
    if (fs::is_directory(p, ec))
      throw InputError(located(option, path), "'" + p + "' is a folder (expected a file)");
  }
  fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) {
    const auto st = fs::status(parent, ec);
    if (fs::exists(st) && !fs::is_directory(st))
      throw InputError(located(option, path), "'" + parent.string() + "' is a file, not a folder");
    if (!fs::exists(st)) {
      fs::create_directories(parent, ec);
      if (ec)
        throw InputError(located(option, path),
                         "cannot create the folder '" + parent.string() + "': " + ec.message());
    }
  }
  // The real test: create the temporary file the atomic write will use, then remove it.
  const bool existed = fs::exists(tmp, ec);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError(located(option, path),
                     "cannot create a file there: " + std::string(std::strerror(errno)));
  ::close(fd);
  if (!existed) fs::remove(tmp, ec);
}

void write_files_atomic(const std::vector<OutputFile>& files, const std::string& option) {
  std::vector<std::string> written;
  auto cleanup = [&] {
    std::error_code ec;
    for (const auto& t : written) fs::remove(t, ec);
  };
  for (const auto& f : files) {
    if (fs::is_directory(f.path)) {
      cleanup();
      throw InputError(located(option, f.path), "is a folder (expected a file)");
    }
    const std::string tmp = f.path + ".tmp";
    std::string why;
    if (!write_whole(tmp, f.text, why)) {
      std::error_code ec;
      fs::remove(tmp, ec);
      cleanup();
      throw InputError(located(option, f.path), "cannot write the file: " + why);
    }
    written.push_back(tmp);
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (::rename(written[i].c_str(), files[i].path.c_str()) != 0) {
      const std::string why = std::strerror(errno);
      written.erase(written.begin(), written.begin() + static_cast<std::ptrdiff_t>(i));
      cleanup();
      throw InputError(located(option, files[i].path),
                       "cannot move the written file into place: " + why);
    }
  }
}

}  // namespace tstsim::scenarios
