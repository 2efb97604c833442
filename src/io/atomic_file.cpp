#include "src/io/atomic_file.h"

#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <system_error>

#include "src/core/error.h"

namespace fs = std::filesystem;

namespace dermis {

namespace {

// why: pid + a process-wide counter keeps concurrent writers (frames of one process, or
// two processes on a farm writing the same frame) from sharing a temporary.
std::atomic<unsigned> g_temp_counter{0};

// The registry of live temporaries a signal handler may unlink: fixed storage, claimed
// and released with atomics only (no allocation, no locks).
constexpr int kSlots = 64;
constexpr size_t kSlotBytes = 4096;
char g_slot_path[kSlots][kSlotBytes];
std::atomic<int> g_slot_state[kSlots];  // 0 free, 1 being filled, 2 live

int claim_slot(const std::string& path) {
  if (path.size() >= kSlotBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slot_state[i].compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slot_path[i], path.c_str(), path.size() + 1);
    g_slot_state[i].store(2);
    return i;
  }
  return -1;  // why: more than 64 concurrent temporaries only loses the fast cleanup
}

void release_slot(int slot) {
  if (slot >= 0) g_slot_state[slot].store(0);
}

thread_local AtomicCommitGroup* t_group = nullptr;

/// SIGINT and SIGTERM blocked in this thread while alive.
struct BlockTermination {
  sigset_t old;
  BlockTermination() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &s, &old);
  }
  ~BlockTermination() { pthread_sigmask(SIG_SETMASK, &old, nullptr); }
};

void rename_or_throw(const std::string& temp, const std::string& final) {
  std::error_code ec;
  fs::rename(temp, final, ec);
  if (ec) throw RenderFailure("cannot write " + final + ": cannot rename " + temp + ": " + ec.message());
}

bool all_digits(const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; }

/// When process `pid` started (field 22 of /proc/<pid>/stat, clock ticks since boot), or -1
/// when it cannot be read. With the pid it names one process: pids are reused (32768 of
/// them on a default Linux), start times of one pid are not.
long long process_start_ticks(long pid) {
  char path[64];
  std::snprintf(path, sizeof path, "/proc/%ld/stat", pid);
  FILE* f = std::fopen(path, "r");
  if (!f) return -1;
  char buf[1024];
  size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  buf[n] = 0;
  // why from the last ')': the command name (field 2) may hold spaces and parentheses.
  const char* q = std::strrchr(buf, ')');
  if (!q) return -1;
  // Fields 3.. follow; the start time is field 22, i.e. the 20th after the ')'.
  int field = 2;
  for (const char* c = q + 1; *c; ++c)
    if (*c == ' ' && ++field == 22) return std::strtoll(c + 1, nullptr, 10);
  return -1;
}

/// This process as temporaries name it: "<pid>@<start ticks>", or "<pid>" without /proc.
const std::string& own_process_id() {
  static const std::string id = [] {
    long long start = process_start_ticks(long(::getpid()));
    std::string s = std::to_string(::getpid());
    if (start >= 0) s.append(1, '@').append(std::to_string(start));
    return s;
  }();
  return id;
}

// why: stems are capped so that a final name near NAME_MAX (255 bytes) still leaves room
// for the prefix and suffix of its temporary (1 + 140 + 5 + 32 + 1 + 10 + 1 + 20 + 1 + 10 +
// 32: dot, stem, ".tmp-", host, "-", pid, "@", start ticks, "-", counter, extension).
std::string temp_prefix(const fs::path& final) {
  std::string s = ".";
  s += final.stem().string().substr(0, 140);
  return s + ".tmp-";
}
std::string temp_ext(const fs::path& final) { return final.extension().string().substr(0, 32); }

}  // namespace

std::string temp_host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return "localhost";
  std::string h(buf);
  for (char& c : h)
    if (c == '/' || c == '-') c = '_';  // why: '-' separates host, pid and counter
  return h.substr(0, 32);
}

AtomicFile::AtomicFile(std::string final_path) : final_(std::move(final_path)) {
  const fs::path p(final_);
  const fs::path dir = p.parent_path();
  if (!dir.empty()) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
      throw RenderFailure("cannot write " + final_ + ": cannot create directory " + dir.string() + ": " + ec.message());
  }
  static const std::string host = temp_host_name();
  const std::string name =
      temp_prefix(p) + host + "-" + own_process_id() + "-" + std::to_string(g_temp_counter++) + temp_ext(p);
  temp_ = (dir / name).string();
  slot_ = claim_slot(temp_);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  std::error_code ec;
  fs::remove(temp_, ec);  // why: nothing to report from a destructor; a missing file is fine
  release_slot(slot_);
}

void AtomicFile::commit() {
  if (t_group) {
    t_group->pending_.push_back({temp_, final_, slot_});
    committed_ = true;  // the group owns the temporary now
    return;
  }
  rename_or_throw(temp_, final_);
  committed_ = true;
  release_slot(slot_);
}

AtomicCommitGroup::AtomicCommitGroup() {
  if (t_group) throw RenderFailure("internal: nested AtomicCommitGroup");
  t_group = this;
}

AtomicCommitGroup::~AtomicCommitGroup() {
  if (t_group == this) t_group = nullptr;
  if (done_) return;
  for (const Entry& e : pending_) {
    std::error_code ec;
    fs::remove(e.temp, ec);
    release_slot(e.slot);
  }
}

void AtomicCommitGroup::commit() {
  t_group = nullptr;
  BlockTermination block;
  for (size_t i = 0; i < pending_.size(); ++i) {
    try {
      rename_or_throw(pending_[i].temp, pending_[i].final);
    } catch (...) {
      pending_.erase(pending_.begin(), pending_.begin() + long(i));  // the destructor removes the rest
      throw;
    }
    release_slot(pending_[i].slot);
  }
  done_ = true;
}

void remove_live_temporaries() noexcept {
  for (int i = 0; i < kSlots; ++i)
    if (g_slot_state[i].load() == 2) ::unlink(g_slot_path[i]);
}

std::vector<std::string> stale_temporaries(const std::vector<std::string>& final_paths, double foreign_age_seconds) {
  // (prefix, extension) of the temporaries each directory may hold.
  std::map<std::string, std::set<std::pair<std::string, std::string>>> wanted;
  for (const std::string& f : final_paths) {
    fs::path p(f);
    std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
    wanted[dir].insert({temp_prefix(p), temp_ext(p)});
  }
  const std::string host = temp_host_name();
  const auto now = std::chrono::system_clock::now();
  std::vector<std::string> stale;
  for (const auto& [dir, names] : wanted) {
    std::error_code ec;
    fs::directory_iterator it(dir, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      size_t tmp = name.rfind(".tmp-");
      if (name.empty() || name[0] != '.' || tmp == std::string::npos) continue;
      // ".<stem>.tmp-<host>-<pid>-<n><ext>", parsed from the right: host names may hold dots.
      const std::string prefix = name.substr(0, tmp + 5);
      const std::string rest = name.substr(tmp + 5);
      size_t dot = rest.find('.', rest.rfind('-') == std::string::npos ? 0 : rest.rfind('-'));
      const std::string ext = dot == std::string::npos ? "" : rest.substr(dot);
      const std::string id = rest.substr(0, rest.size() - ext.size());
      if (!names.count({prefix, ext})) continue;
      size_t d2 = id.rfind('-');
      if (d2 == std::string::npos || d2 == 0) continue;
      size_t d1 = id.rfind('-', d2 - 1);
      if (d1 == std::string::npos) continue;
      const std::string who = id.substr(0, d1), proc = id.substr(d1 + 1, d2 - d1 - 1), n = id.substr(d2 + 1);
      // "<pid>" (written before start times were recorded) or "<pid>@<start ticks>".
      const size_t at = proc.find('@');
      const std::string pid = proc.substr(0, at), start = at == std::string::npos ? "" : proc.substr(at + 1);
      if (!all_digits(pid) || !all_digits(n) || (at != std::string::npos && !all_digits(start))) continue;
      bool is_stale = false;
      if (who == host) {
        const long p = std::stol(pid);
        if (!start.empty()) {
          // Stale unless that very process runs: same pid and same start time (a pid reused
          // by another process, even this one, does not keep a dead writer's file alive).
          const long long now_start = process_start_ticks(p);
          if (now_start >= 0)
            is_stale = now_start != std::stoll(start);
          else  // why: no /proc entry: gone, unless /proc cannot be read at all (then ask kill)
            is_stale = ::kill(pid_t(p), 0) != 0 && errno == ESRCH;
        } else {
          // why: kill(pid, 0) fails with ESRCH only when no such process exists (EPERM: alive).
          is_stale = p != long(::getpid()) && ::kill(pid_t(p), 0) != 0 && errno == ESRCH;
        }
      } else {
        struct stat st;
        if (::stat(it->path().c_str(), &st) == 0) {
          const auto mtime = std::chrono::system_clock::from_time_t(st.st_mtime);
          is_stale = std::chrono::duration<double>(now - mtime).count() > foreign_age_seconds;
        }
      }
      if (is_stale) stale.push_back(it->path().string());
    }
  }
  return stale;
}

}  // namespace dermis
