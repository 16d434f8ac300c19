// The kill tests: the built `vbc` binary run as a child process, killed at random moments, on a
// tiny rig.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <signal.h>

#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <thread>
#include <string>
#include <vector>

#include "vbc/camera/calibration_io.h"
#include "vbc/camera/camera.h"

namespace vbc::testing {

// Runs `vbc args...`; returns the pid (the child's stdout/stderr go to /dev/null).
inline pid_t SpawnVbc(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    (void)!freopen("/dev/null", "w", stdout);
    (void)!freopen("/dev/null", "w", stderr);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(VBC_EXE));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(VBC_EXE, argv.data());
    _exit(127);
  }
  return pid;
}

// The child's exit code, or minus the signal that ended it.
inline int WaitVbc(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// Starts `vbc args...` up to `attempts` times and kills each run with SIGKILL after a random share
// in [from, to) of `full_ms` (seeded by `seed`), until `max_kills` runs were killed. Returns the
// kills; a run that ended before its kill must have succeeded, else -1.
inline int KillAtRandomMoments(const std::vector<std::string>& args, double full_ms, uint32_t seed, double from,
                               double to, int max_kills, int attempts) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> when(from, to);
  int kills = 0;
  for (int attempt = 0; attempt < attempts && kills < max_kills; ++attempt) {
    const pid_t pid = SpawnVbc(args);
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(when(rng) * full_ms));
    const bool was_running = kill(pid, SIGKILL) == 0;
    const int rc = WaitVbc(pid);
    if (was_running && rc == -SIGKILL) {
      ++kills;
    } else if (rc != 0) {
      return -1;
    }
  }
  return kills;
}

// cameras.json: 3 cameras of 160x120 (45 degrees vertical field of view) on a circle of 3.5 m at
// 1.3 m height, looking at (0, 0.9, 0).
inline void WriteThreeCameraRig(const std::filesystem::path& path) {
  std::vector<Camera> cameras;
  for (int c = 0; c < 3; ++c) {
    const double a = 2 * M_PI * c / 3;
    cameras.push_back(LookAtCamera("c" + std::to_string(c), Vec3d(3.5 * std::sin(a), 1.3, 3.5 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 160, 120));
  }
  WriteCamerasJson(path, cameras);
}

}  // namespace vbc::testing
