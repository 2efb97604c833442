#pragma once
// Helpers for end-to-end tests of the `dermis` executable: run it (captured or in the
// background), scratch folders, small shots and cage sequences written on the fly, and
// listings that show temporaries.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace dermis::test {

namespace fs = std::filesystem;

inline std::string dermis_bin() {
  const char* b = std::getenv("DERMIS_BIN");
  return std::string(b ? b : "build/bin") + "/dermis";
}
inline std::string source_dir() {
  const char* s = std::getenv("DERMIS_SOURCE");
  return s ? s : ".";
}
inline std::string demo_shot() { return source_dir() + "/examples/07_farm_demo/shot.json"; }

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

/// A fresh folder under the system's temporary folder, removed on destruction.
class Scratch {
 public:
  explicit Scratch(const std::string& name)
      : path_(fs::temp_directory_path() / ("dermis_app_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  std::string operator/(const std::string& rel) const { return (path_ / rel).string(); }
  /// File names in `sub` (hidden ones included), sorted.
  std::vector<std::string> listing(const std::string& sub = "") const {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(path_ / sub, ec)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  /// Temporaries AtomicFile leaves while writing (".<name>.tmp-...").
  std::vector<std::string> temporaries(const std::string& sub = "") const {
    std::vector<std::string> t;
    for (const std::string& n : listing(sub))
      if (n[0] == '.' && n.find(".tmp-") != std::string::npos) t.push_back(n);
    return t;
  }

 private:
  fs::path path_;
};

struct RunResult {
  int code = -1;
  std::string out, err;
};

/// Runs `dermis ARGS` through the shell with stdout and stderr captured.
inline RunResult run_dermis(const std::string& args) {
  Scratch io("io" + std::to_string(std::rand()));
  std::string cmd = dermis_bin() + " " + args + " >" + (io / "out") + " 2>" + (io / "err") + " </dev/null";
  int st = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(io / "out");
  r.err = slurp(io / "err");
  return r;
}

/// `dermis` started in the background (no shell), stdout and stderr to files in `logs`.
class Background {
 public:
  Background(const std::vector<std::string>& args, const fs::path& logs) : out_(logs / "out"), err_(logs / "err") {
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<std::string> all{dermis_bin()};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (std::string& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      if (!std::freopen(out_.c_str(), "w", stdout) || !std::freopen(err_.c_str(), "w", stderr)) ::_exit(126);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~Background() {
    if (pid_ > 0 && !done_) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  pid_t pid() const { return pid_; }
  bool running() {
    if (done_) return false;
    int st = 0;
    pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) finish(st);
    return !done_;
  }
  void signal(int sig) { ::kill(pid_, sig); }
  /// Waits for the exit; the exit status, 128 + signal when killed by one.
  int wait() {
    if (!done_) {
      int st = 0;
      while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
      }
      finish(st);
    }
    return code_;
  }
  std::string out() const { return slurp(out_); }
  std::string err() const { return slurp(err_); }

 private:
  void finish(int st) {
    done_ = true;
    code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  pid_t pid_ = -1;
  bool done_ = false;
  int code_ = -1;
  fs::path out_, err_;
};

/// Polls `pred` every 20 ms for at most `seconds`; true when it held.
template <class Pred>
bool wait_for(Pred pred, double seconds) {
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

/// A Catmull-Clark cube cage (8 vertices, 6 quads) scaled by `s` and lifted by `y`;
/// `extra` is appended (tags).
inline std::string cube_cage(float s, float y, const std::string& extra = "") {
  std::ostringstream o;
  for (int i = 0; i < 8; ++i)
    o << "v " << ((i & 1) ? s : -s) << " " << y + ((i & 2) ? s : -s) << " " << ((i & 4) ? s : -s) << "\n";
  o << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n" << extra;
  return o.str();
}

/// A small shot in `dir`: a cube cage sequence "cube.####.obj" (frames `first`..`last`,
/// growing), subdivided, under a camera with `shutter`, AOVs `aovs` (a JSON array).
inline std::string cage_sequence_shot(const fs::path& dir, int first, int last, const std::string& shutter = "[0, 0]",
                                      const std::string& aovs = "[]", const std::string& frames = "[1, 4]") {
  for (int f = first; f <= last; ++f) {
    char name[64];
    std::snprintf(name, sizeof name, "cube.%04d.obj", f);
    write_file(dir / name, cube_cage(0.5f + 0.05f * f, 0.1f * f));
  }
  const fs::path shot = dir / "shot.json";
  write_file(shot, R"({
  "version": 1,
  "render": {"resolution": [32, 18], "spp": 2, "frames": )" +
                       frames + R"(, "aovs": )" + aovs + R"(, "output": "out/f.####.exr"},
  "camera": {"look_at": {"eye": [0, 1, 5], "target": [0, 0.3, 0]}, "shutter": )" +
                       shutter + R"(},
  "lights": [{"type": "environment", "color": [1, 1, 1], "intensity": 1}],
  "materials": {"clay": {}},
  "objects": [{"name": "cube", "mesh": "cube.####.obj", "material": "clay", "subdiv": {"level": 1}}]
})");
  return shot.string();
}

}  // namespace dermis::test
