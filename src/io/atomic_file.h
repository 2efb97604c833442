#pragma once
/// Write-then-rename for output files: a reader (a viewer, a comp, a farm's frame check)
/// never sees a half-written image under its final name. Several files (a frame's EXR and
/// its PNG preview) can be committed together, a signal handler can remove every live
/// temporary, and a new render can find the temporaries that crashed runs left behind.

#include <string>
#include <vector>

namespace dermis {

/// A temporary sibling of an output file. Construction creates the output's missing
/// directories; `commit()` renames the temporary onto the final name (replacing an existing
/// file); destruction without a commit removes the temporary. Throws dermis::RenderFailure
/// (naming the output file) when a directory cannot be created or the rename fails.
class AtomicFile {
 public:
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Where to write: ".<name>.tmp-<host>-<pid>@<start>-<n><ext>" in the output's directory
  /// (<start>: when the process started, in clock ticks since boot). It keeps the extension
  /// and lives on the same file system, so the rename is atomic; the host and process make
  /// it unique on a farm and tell a crashed run's leftovers from a live writer's, even once
  /// its pid is reused (stale_temporaries).
  const std::string& temp_path() const { return temp_; }
  const std::string& final_path() const { return final_; }
  /// Rename the temporary onto the final path; inside an AtomicCommitGroup of this thread
  /// the rename is deferred to the group's commit().
  void commit();

 private:
  std::string final_, temp_;
  int slot_ = -1;  // entry in the signal-safe registry of live temporaries
  bool committed_ = false;
};

/// Defers the commits of every AtomicFile of this thread while alive, so that files that
/// belong together appear together: commit() renames them (in the order they were
/// committed) with SIGINT and SIGTERM blocked in this thread; destruction without commit()
/// removes their temporaries. Groups do not nest. Throws RenderFailure as AtomicFile does.
class AtomicCommitGroup {
 public:
  AtomicCommitGroup();
  ~AtomicCommitGroup();
  AtomicCommitGroup(const AtomicCommitGroup&) = delete;
  AtomicCommitGroup& operator=(const AtomicCommitGroup&) = delete;
  void commit();

 private:
  friend class AtomicFile;
  struct Entry {
    std::string temp, final;
    int slot;
  };
  std::vector<Entry> pending_;
  bool done_ = false;
};

/// Unlinks every temporary that is still alive (not committed nor removed). Only
/// async-signal-safe calls: for a signal handler that is about to _exit().
void remove_live_temporaries() noexcept;

/// The temporaries that AtomicFile left for any of `final_paths` (any host, any process)
/// and that no live writer owns: those of this host whose process is gone (no process with
/// that pid, or one that started at another time), and those of
/// other hosts older than `foreign_age_seconds` (a writer elsewhere cannot be asked).
/// Each directory is listed once.
std::vector<std::string> stale_temporaries(const std::vector<std::string>& final_paths,
                                           double foreign_age_seconds = 24 * 3600.0);

/// This machine's name as temporaries record it (at most 32 characters).
std::string temp_host_name();

}  // namespace dermis
