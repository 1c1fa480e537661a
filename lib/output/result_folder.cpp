#include "output/result_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace trajopt::output {
namespace fs = std::filesystem;

const std::vector<std::string>& result_file_names() {
  static const std::vector<std::string> names{"summary.csv",     "parameters.csv", "trajectory.csv",
                                              "events.csv",      "final_state.csv", "steps.csv",
                                              "mbh_log.csv",     "cpu_times.csv",  "scenario.yaml",
                                              "refined_trajectory.csv", "refined_controls.csv", "refine_log.csv"};
  return names;
}

namespace {

// `dir` as an absolute path without a trailing separator, symbolic links of existing parts
// resolved (the rename must act on the real folder).
fs::path resolved(const fs::path& dir) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(dir.empty() ? fs::path(".") : dir), ec);
  if (ec) p = fs::absolute(dir).lexically_normal();
  if (p.filename().empty() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

// "<digits>" → pid, else 0.
pid_t parse_pid(std::string_view s) {
  if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return 0;
  return static_cast<pid_t>(std::stol(std::string(s)));
}

bool process_gone(pid_t pid) { return pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH; }

// A file of an earlier result set (or one of its temporaries "<name>.tmp-<pid>").
bool is_result_entry(const fs::directory_entry& e) {
  std::error_code ec;
  if (!e.is_regular_file(ec) || e.is_symlink(ec)) return false;
  std::string name = e.path().filename().string();
  const auto tmp = name.find(".tmp-");
  if (tmp != std::string::npos && parse_pid(std::string_view(name).substr(tmp + 5)) > 0) name.resize(tmp);
  const auto& known = result_file_names();
  return std::find(known.begin(), known.end(), name) != known.end();
}

// The first entry of an existing folder that is not a result file (empty: none).
std::string foreign_entry(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (!is_result_entry(e)) return e.path().filename().string();
  if (ec) return fmt::format("(unreadable: {})", ec.message());
  return {};
}

void sync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

std::string staging_name(const fs::path& target, const char* kind) {
  static std::atomic<unsigned> counter{0};
  return fmt::format(".{}.{}-{}-{}", target.filename().string(), kind, ::getpid(), counter++);
}

// Puts the complete folder `staging` where `target` is, replacing an earlier result set there.
void swap_in(const fs::path& staging, const fs::path& target) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    if (::rename(staging.c_str(), target.c_str()) == 0) return;  // target absent (or an empty folder)
    if (errno != ENOTEMPTY && errno != EEXIST)
      throw std::runtime_error(fmt::format("cannot create {}: {}", target.string(), std::strerror(errno)));
    const std::string foreign = foreign_entry(target);
    if (!foreign.empty())
      throw std::runtime_error(fmt::format("{} holds {}, which is not a trajopt result file: not replaced",
                                           target.string(), foreign));
    if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
      std::error_code ec;
      fs::remove_all(staging, ec);  // now the previous set
      return;
    }
    if (errno == ENOENT) continue;  // removed meanwhile (another writer): try the plain rename again
    if (errno != EINVAL && errno != ENOSYS)
      throw std::runtime_error(fmt::format("cannot replace {}: {}", target.string(), std::strerror(errno)));
    // A file system without RENAME_EXCHANGE: two renames, the previous set kept until the second.
    const fs::path old = target.parent_path() / staging_name(target, "old");
    if (::rename(target.c_str(), old.c_str()) != 0) {
      if (errno == ENOENT) continue;
      throw std::runtime_error(fmt::format("cannot replace {}: {}", target.string(), std::strerror(errno)));
    }
    if (::rename(staging.c_str(), target.c_str()) != 0) {
      const int err = errno;
      ::rename(old.c_str(), target.c_str());
      if (err == ENOTEMPTY || err == EEXIST) continue;
      throw std::runtime_error(fmt::format("cannot replace {}: {}", target.string(), std::strerror(err)));
    }
    std::error_code ec;
    fs::remove_all(old, ec);
    return;
  }
  throw std::runtime_error(fmt::format("cannot replace {}: other processes keep replacing it", target.string()));
}

}  // namespace

std::size_t remove_stale_temporaries(const fs::path& dir) {
  const fs::path target = resolved(dir);
  std::size_t removed = 0;
  std::error_code ec;
  for (const char* kind : {".tmp-", ".old-"}) {
    const std::string prefix = "." + target.filename().string() + kind;
    for (const auto& e : fs::directory_iterator(target.parent_path(), ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string rest = name.substr(prefix.size());
      if (!process_gone(parse_pid(rest.substr(0, rest.find('-'))))) continue;
      std::error_code rm;
      fs::remove_all(e.path(), rm);
      if (!rm) ++removed;
    }
  }
  return removed;
}

namespace {

// Why no folder can be created in `dir` (or, if it does not exist yet, in its nearest existing
// ancestor), probed by creating and removing one: access(2) says yes to root even on /proc.
std::string cannot_create_folders_in(const fs::path& dir, const std::string& shown) {
  std::error_code ec;
  fs::path q = dir;
  while (!fs::exists(q, ec) && q.has_parent_path() && q.parent_path() != q) q = q.parent_path();
  if (!fs::is_directory(q, ec)) return fmt::format("{}: {} is not a directory", shown, q.string());
  const fs::path probe = q / staging_name(dir, "probe");
  if (::mkdir(probe.c_str(), 0700) != 0)
    return fmt::format("{}: cannot create folders in {}: {}", shown, q.string(), std::strerror(errno));
  ::rmdir(probe.c_str());
  return {};
}

}  // namespace

std::string unusable_result_folder(const fs::path& dir) {
  std::error_code ec;
  const fs::path p = resolved(dir);
  const std::string shown = dir.string();
  if (p == p.root_path()) return fmt::format("{}: a result set replaces its folder, not the root folder", shown);
  const fs::path cwd = fs::current_path(ec);
  if (!ec) {
    if (std::mismatch(p.begin(), p.end(), cwd.begin(), cwd.end()).first == p.end())
      return fmt::format("{}: is (or contains) the current folder, which a result set would replace", shown);
  }
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) return fmt::format("{}: not a directory", shown);
    const std::string foreign = foreign_entry(p);
    if (!foreign.empty())
      return fmt::format("{}: holds {}, which is not a trajopt result file (a result set replaces the whole "
                         "folder: choose a new or empty one)",
                         shown, foreign);
  }
  // The staging folder is created beside the target: probe that a folder can be created there.
  return cannot_create_folders_in(p.parent_path(), shown);
}

std::string unusable_output_folder(const fs::path& dir) {
  std::error_code ec;
  const fs::path p = resolved(dir);
  const std::string shown = dir.string();
  if (fs::exists(p, ec) && !fs::is_directory(p, ec)) return fmt::format("{}: not a directory", shown);
  return cannot_create_folders_in(p, shown);
}

void write_result_folder(const fs::path& dir, const FileSet& files,
                         const std::function<void(std::size_t files_done)>& after_file) {
  const fs::path target = resolved(dir);
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create folder {}: {}", target.parent_path().string(), ec.message()));
  remove_stale_temporaries(target);
  const fs::path staging = target.parent_path() / staging_name(target, "tmp");
  if (::mkdir(staging.c_str(), 0777) != 0)
    throw std::runtime_error(fmt::format("cannot create folder {}: {}", staging.string(), std::strerror(errno)));
  try {
    for (std::size_t i = 0; i < files.size(); ++i) {
      write_synced_file(staging / files[i].first, files[i].second, (dir / files[i].first).string());
      if (after_file) after_file(i + 1);
    }
    sync_directory(staging);
    swap_in(staging, target);
    sync_directory(target.parent_path());
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
}

}  // namespace trajopt::output
