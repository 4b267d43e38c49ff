#include "app/file_watcher.h"

#include <poll.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace manylight {
namespace fs = std::filesystem;

FileWatcher::FileWatcher() : fd_(inotify_init1(IN_NONBLOCK | IN_CLOEXEC)) {
  if (fd_ < 0) throw std::runtime_error(std::string("inotify: ") + strerror(errno));
}

FileWatcher::~FileWatcher() { close(fd_); }

void FileWatcher::watch(const fs::path& folder, bool recursive) {
  const uint32_t events = IN_CLOSE_WRITE | IN_MOVED_TO | IN_CREATE | IN_DELETE | IN_MOVED_FROM;
  int wd = inotify_add_watch(fd_, folder.c_str(), events);
  if (wd < 0) throw std::runtime_error("cannot watch " + folder.string() + ": " + strerror(errno));
  folders_[wd] = folder;
  if (!recursive) return;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator(); ++it)
    if (it->is_directory()) watch(it->path(), false);
}

bool FileWatcher::read(int timeoutMs) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeoutMs) <= 0) return false;
  alignas(inotify_event) char buffer[8192];
  bool any = false;
  for (;;) {
    ssize_t n = ::read(fd_, buffer, sizeof buffer);
    if (n <= 0) break;
    for (char* at = buffer; at < buffer + n;) {
      const auto* event = reinterpret_cast<const inotify_event*>(at);
      auto folder = folders_.find(event->wd);
      if (folder != folders_.end() && event->len > 0 && !(event->mask & IN_ISDIR)) {
        pending_.insert(folder->second / event->name);
        any = true;
      }
      at += sizeof(inotify_event) + event->len;
    }
  }
  return any;
}

const std::set<fs::path>& FileWatcher::poll() {
  read(0);
  return pending_;
}

std::set<fs::path> FileWatcher::wait(int quietMs, const std::atomic<bool>& stop) {
  while (pending_.empty() && !stop) read(100);
  while (!stop && read(quietMs)) {
  }
  return std::exchange(pending_, {});
}

}  // namespace manylight
