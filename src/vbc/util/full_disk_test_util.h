// Tests on a full disk: runs a function in a child process that mounts a tiny tmpfs (in its own
// user and mount namespaces, so no privileges are needed), fills it, and reports the message of
// the InputError the function throws. Skips where namespaces are not available.
#pragma once

#include <fcntl.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>

#include "vbc/util/exception.h"

namespace vbc::testing {

// The InputError message `write(folder)` threw in a child process whose `folder` is a full 64 KiB
// tmpfs; "no error" when it threw none, "other error: ..." for another exception; nullopt when
// the child could not mount the tmpfs (the test should skip).
inline std::optional<std::string> MessageOnFullDisk(const std::filesystem::path& folder,
                                                    const std::function<void(const std::filesystem::path&)>& write) {
  std::filesystem::create_directories(folder);
  int fds[2];
  if (::pipe(fds) != 0) return std::nullopt;
  const pid_t pid = ::fork();
  if (pid < 0) return std::nullopt;
  if (pid == 0) {
    ::close(fds[0]);
    auto report = [&](const std::string& s) {
      (void)!::write(fds[1], s.data(), s.size());
      ::_exit(0);
    };
    const uid_t uid = ::getuid();
    const gid_t gid = ::getgid();
    if (::unshare(CLONE_NEWUSER | CLONE_NEWNS) != 0) ::_exit(1);
    auto write_file = [](const char* path, const std::string& text) {
      const int fd = ::open(path, O_WRONLY);
      if (fd < 0) return;
      (void)!::write(fd, text.data(), text.size());
      ::close(fd);
    };
    write_file("/proc/self/setgroups", "deny");
    write_file("/proc/self/uid_map", std::to_string(uid) + " " + std::to_string(uid) + " 1");
    write_file("/proc/self/gid_map", std::to_string(gid) + " " + std::to_string(gid) + " 1");
    if (::mount("tmpfs", folder.c_str(), "tmpfs", 0, "size=64k") != 0) ::_exit(1);
    {  // fill it
      std::ofstream fill(folder / "fill", std::ios::binary);
      const std::string block(4096, 'x');
      for (int i = 0; i < 64 && fill; ++i) fill.write(block.data(), block.size());
    }
    try {
      write(folder);
    } catch (const InputError& e) {
      report(e.what());
    } catch (const std::exception& e) {
      report(std::string("other error: ") + e.what());
    }
    report("no error");
  }
  ::close(fds[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof(buffer))) > 0;) message.append(buffer, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || message.empty()) return std::nullopt;
  return message;
}

}  // namespace vbc::testing
