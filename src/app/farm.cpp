#include "src/app/farm.h"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "src/app/batch.h"
#include "src/app/frame_list.h"
#include "src/core/error.h"
#include "src/core/version.h"
#include "src/io/frame_check.h"
#include "src/render/renderer.h"

extern char** environ;

namespace fs = std::filesystem;

namespace dermis {

namespace {

using Json = nlohmann::json;

std::string utc_stamp(const char* format) {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

/// Writes `text` to `path` atomically (temporary sibling, then rename), with `mode`.
void write_text(const fs::path& path, const std::string& text, mode_t mode = 0644) {
  std::string name(1, '.');
  name.append(path.filename().string()).append(".tmp-").append(std::to_string(::getpid()));
  const fs::path tmp = path.parent_path() / name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw RenderFailure("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  ::chmod(tmp.c_str(), mode);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RenderFailure("cannot write " + path.string() + ": " + ec.message());
  }
}

std::string this_executable() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("dermis") : p.string();
}

/// The `dermis render` command line of one task, with its frames in "$frames".
std::string task_command(const FarmSubmitCommand& cmd, const PreparedShot& p, const std::string& bin,
                         const std::string& shot) {
  std::string c = shell_quote(bin) + " render " + shell_quote(shot) + " --frames \"$frames\" --resume" +
                  " --no-contact-sheet -o " + shell_quote(p.shot.render.output);
  const RenderOverrides& o = cmd.overrides;
  if (o.spp) c += " --spp " + std::to_string(*o.spp);
  if (o.width) c += " --res " + std::to_string(*o.width) + "x" + std::to_string(*o.height);
  if (o.seed) c += " --seed " + std::to_string(*o.seed);
  if (!cmd.preview) c += " --no-preview";
  // why: the CPUs Slurm gave the job on this node, not every core (tasks share nodes).
  c += cmd.threads > 0 ? " --threads " + std::to_string(cmd.threads) : " --threads \"${SLURM_CPUS_ON_NODE:-0}\"";
  return c;
}

std::string sbatch_header(const FarmSubmitCommand& cmd, const std::string& name, const fs::path& log) {
  std::string h = "#!/bin/bash\n";
  h += "#SBATCH --job-name=" + name + "\n";
  h += "#SBATCH --output=" + log.string() + "\n";
  // why: a requeued task appends to its log, so the failed attempt's output stays readable.
  h += "#SBATCH --open-mode=append\n";
  if (!cmd.partition.empty()) h += "#SBATCH --partition=" + cmd.partition + "\n";
  if (!cmd.time.empty()) h += "#SBATCH --time=" + cmd.time + "\n";
  return h;
}

std::string tasks_script(const FarmSubmitCommand& cmd, const PreparedShot& p, const std::string& bin,
                         const std::string& shot, const std::vector<std::vector<int>>& chunks, const fs::path& farm,
                         const std::string& name) {
  std::string s = sbatch_header(cmd, name, farm / "logs" / "task-%a.log");
  s += "#SBATCH --array=0-" + std::to_string(chunks.size() - 1) + "\n";
  s += "#SBATCH --requeue\n";
  s += "# Written by dermis " + std::string(kVersion) + " farm submit: one array task per chunk of frames.\n";
  s += "# A task that fails (not for bad input, exit 2) is requeued once; --resume keeps its finished frames.\n";
  s += "set -u\nchunks=(";
  for (const auto& c : chunks) s.append(1, ' ').append(format_frame_list(c));
  s += " )\n";
  s += "frames=\"${chunks[$SLURM_ARRAY_TASK_ID]}\"\n";
  s += "restarts=\"${SLURM_RESTART_COUNT:-0}\"\n";
  s += "echo \"dermis farm: task $SLURM_ARRAY_TASK_ID (job ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}), attempt "
       "$((restarts + 1)) on $(hostname): frames $frames\"\n";
  s += task_command(cmd, p, bin, shot) + "\n";
  s += "rc=$?\n";
  s += "if [ \"$rc\" -ne 0 ] && [ \"$rc\" -ne 2 ] && [ \"$restarts\" -lt 1 ]; then\n";
  s += "  echo \"dermis farm: task $SLURM_ARRAY_TASK_ID failed with exit $rc; requeueing it once\"\n";
  s += "  scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\"\n";
  s += "fi\n";
  s += "echo \"dermis farm: task $SLURM_ARRAY_TASK_ID exit $rc\"\n";
  s += "exit \"$rc\"\n";
  return s;
}

std::string finish_script(const FarmSubmitCommand& cmd, const PreparedShot& p, const std::string& bin,
                          const fs::path& farm, const std::string& name) {
  std::string s = sbatch_header(cmd, name + "-finish", farm / "logs" / "finish.log");
  s += "# Runs after every task of the array (whatever their outcome): the contact sheet of all\n";
  s += "# frames, and the list of missing ones (exit 1 when any is missing).\n";
  s += "set -u\n";
  s += shell_quote(bin) + " contact-sheet " + shell_quote(p.shot.render.output) + " --frames " +
       format_frame_list(p.frames) + " -o " + shell_quote(p.plan.contact_sheet) + "\n";
  s += "rc=$?\n";
  s += "echo \"dermis farm: finished, exit $rc\"\n";
  s += "exit \"$rc\"\n";
  return s;
}

/// The job id of `sbatch --parsable` output ("123" or "123;cluster").
std::string parse_job_id(const std::string& out) {
  std::string id = out.substr(0, out.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) return "";
  return id;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) {
    if (c == '\'')
      q.append("'\\''");
    else
      q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

int run_capture(const std::vector<std::string>& argv, std::string& out, std::string& err) {
  out.clear();
  err.clear();
  // why: close-on-exec, so that only the child's stdout and stderr hold the write ends; a
  // daemon the child starts must not keep the pipes open (they would never reach EOF).
  int po[2], pe[2];
  if (::pipe2(po, O_CLOEXEC) != 0) return -1;
  if (::pipe2(pe, O_CLOEXEC) != 0) {
    ::close(po[0]), ::close(po[1]);
    return -1;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, po[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&fa, pe[1], STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(po[1]);
  ::close(pe[1]);
  if (rc != 0) {
    ::close(po[0]), ::close(pe[0]);
    err = std::string("cannot run ") + argv[0] + ": " + std::strerror(rc);
    return -1;
  }
  // Both pipes drained together, so that neither can fill and block the child.
  pollfd fds[2] = {{po[0], POLLIN, 0}, {pe[0], POLLIN, 0}};
  std::string* sinks[2] = {&out, &err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, size_t(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::vector<int> parse_slurm_task_ids(const std::string& value) {
  std::string v = value.substr(0, value.find('%'));
  if (!v.empty() && v.front() == '[') v.erase(0, 1);
  if (!v.empty() && v.back() == ']') v.pop_back();
  std::vector<int> ids;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ',')) {
    int a = 0, b = 0;
    size_t dash = item.find('-');
    auto num = [](const std::string& s, int& out) {
      auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
      return ec == std::errc() && p == s.data() + s.size() && out >= 0;
    };
    if (dash == std::string::npos) {
      if (num(item, a)) ids.push_back(a);
    } else if (num(item.substr(0, dash), a) && num(item.substr(dash + 1), b) && b >= a && b - a < 1000000) {
      for (int i = a; i <= b; ++i) ids.push_back(i);
    }
  }
  return ids;
}

int run_farm_submit(const FarmSubmitCommand& cmd) {
  try {
    PreparedShot p = prepare_shot(cmd.shot, cmd.overrides, cmd.preview, std::nullopt, nullptr);
    const std::string shot = fs::absolute(cmd.shot).string();
    const std::string bin = cmd.dermis_bin.empty() ? this_executable() : fs::absolute(cmd.dermis_bin).string();
    if (!cmd.dermis_bin.empty() && ::access(bin.c_str(), X_OK) != 0)
      throw Error("", "--dermis-bin", bin + " is not an executable file");
    const std::string stem = fs::path(shot).parent_path().filename().string() + "-" + fs::path(shot).stem().string();
    const fs::path farm =
        cmd.farm_dir.empty() ? fs::path(p.plan.stats).parent_path() / "farm" / (stem + "-" + utc_stamp("%Y%m%d-%H%M%S"))
                             : fs::absolute(cmd.farm_dir);
    std::error_code ec;
    fs::create_directories(farm / "logs", ec);
    if (ec) throw Error("", "--farm-dir", "cannot create " + (farm / "logs").string() + ": " + ec.message());
    const std::vector<std::vector<int>> chunks = chunk_frames(p.frames, cmd.chunk);
    const std::string name = "dermis-" + stem;
    write_text(farm / "tasks.sh", tasks_script(cmd, p, bin, shot, chunks, farm, name), 0755);
    write_text(farm / "finish.sh", finish_script(cmd, p, bin, farm, name), 0755);

    Json manifest = {{"version", 1},
                     {"dermis", bin},
                     {"shot", shot},
                     {"frames", format_frame_list(p.frames)},
                     {"chunk", cmd.chunk},
                     {"tasks", Json::array()},
                     {"output", p.shot.render.output},
                     {"preview", cmd.preview},
                     {"width", p.shot.render.width},
                     {"height", p.shot.render.height},
                     {"channels", frame_channels(p.shot.render.aovs)},
                     {"contact_sheet", p.plan.contact_sheet},
                     {"farm_dir", farm.string()},
                     {"created", utc_stamp("%Y-%m-%dT%H:%M:%SZ")}};
    for (const auto& c : chunks) manifest["tasks"].push_back(format_frame_list(c));
    write_text(farm / "manifest.json", manifest.dump(2) + "\n");

    const std::vector<std::string> submit_tasks = {"sbatch", "--parsable", (farm / "tasks.sh").string()};
    auto finish_cmd = [&](const std::string& id) {
      return std::vector<std::string>{"sbatch", "--parsable", "--dependency=afterany:" + id,
                                      (farm / "finish.sh").string()};
    };
    std::printf("dermis farm: %zu frames in %zu tasks of up to %d; scripts, logs and manifest in %s\n", p.frames.size(),
                chunks.size(), cmd.chunk, farm.string().c_str());
    if (cmd.dry_run) {
      std::string a, b;
      for (const std::string& s : submit_tasks) a += shell_quote(s) + " ";
      for (const std::string& s : finish_cmd("<array job id>")) b += shell_quote(s) + " ";
      std::printf("dry run, nothing submitted; would run:\n  %s\n  %s\n", a.c_str(), b.c_str());
      return kExitOk;
    }
    std::string out, err;
    int rc = run_capture(submit_tasks, out, err);
    const std::string array_id = rc == 0 ? parse_job_id(out) : "";
    if (array_id.empty()) {
      std::fprintf(stderr, "dermis farm: sbatch failed (exit %d): %s%s\n", rc, trimmed(err).c_str(),
                   trimmed(out).c_str());
      return kExitRenderFailure;
    }
    rc = run_capture(finish_cmd(array_id), out, err);
    const std::string finish_id = rc == 0 ? parse_job_id(out) : "";
    manifest["array_job"] = array_id;
    manifest["finish_job"] = finish_id;
    write_text(farm / "manifest.json", manifest.dump(2) + "\n");
    if (finish_id.empty()) {
      std::fprintf(stderr, "dermis farm: submitted array job %s, but the finishing job failed (exit %d): %s\n",
                   array_id.c_str(), rc, trimmed(err).c_str());
      return kExitRenderFailure;
    }
    std::printf("submitted array job %s (%zu tasks) and finishing job %s\n", array_id.c_str(), chunks.size(),
                finish_id.c_str());
    std::printf("follow it with: dermis farm status %s\n", array_id.c_str());
    return kExitOk;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dermis farm: %s\n", e.what());
    return kExitRenderFailure;
  }
}

namespace {

/// One record of `scontrol -o show job`: its Key=Value fields.
std::map<std::string, std::string> fields_of(const std::string& line) {
  std::map<std::string, std::string> f;
  std::stringstream ss(line);
  std::string tok;
  while (ss >> tok) {
    size_t eq = tok.find('=');
    if (eq != std::string::npos) f[tok.substr(0, eq)] = tok.substr(eq + 1);
  }
  return f;
}

struct TaskState {
  std::string state = "UNKNOWN";
  int restarts = 0;
  std::string exit_code;
};

}  // namespace

int run_farm_status(const FarmStatusCommand& cmd) {
  try {
    std::string out, err;
    const int sc = run_capture({"scontrol", "-o", "show", "job", cmd.job}, out, err);
    std::vector<std::map<std::string, std::string>> records;
    if (sc == 0) {
      std::stringstream ss(out);
      std::string line;
      while (std::getline(ss, line))
        if (!line.empty()) records.push_back(fields_of(line));
    }
    fs::path manifest_path = cmd.manifest;
    if (manifest_path.empty()) {
      std::string script;
      for (const auto& r : records)
        if (r.count("Command")) script = r.at("Command");
      if (script.empty())
        throw Error("", "",
                    "dermis farm status: Slurm does not know job " + cmd.job +
                        (sc == 0 ? "" : " (" + trimmed(err) + ")") +
                        "; give the submission's manifest with --manifest FARM_DIR/manifest.json");
      manifest_path = fs::path(script).parent_path() / "manifest.json";
      std::error_code ec;
      if (!fs::exists(manifest_path, ec))
        throw Error("", "",
                    "dermis farm status: job " + cmd.job +
                        " is not a dermis farm job (no manifest.json beside its script " + script + ")");
    }
    std::ifstream in(manifest_path);
    if (!in) throw Error(manifest_path.string(), "", "cannot open the farm manifest");
    Json m = Json::parse(in, nullptr, false);
    if (m.is_discarded() || !m.contains("tasks") || !m.contains("output"))
      throw Error(manifest_path.string(), "", "not a dermis farm manifest");

    // Slurm's view: the state of each array task (the finishing job is a record of its own).
    std::map<int, TaskState> tasks;
    for (const auto& r : records) {
      auto it = r.find("ArrayTaskId");
      if (it == r.end()) continue;
      TaskState t;
      t.state = r.count("JobState") ? r.at("JobState") : "UNKNOWN";
      t.restarts = r.count("Restarts") ? std::atoi(r.at("Restarts").c_str()) : 0;
      t.exit_code = r.count("ExitCode") ? r.at("ExitCode") : "";
      for (int id : parse_slurm_task_ids(it->second)) tasks[id] = t;
    }
    // The disk's view: which frames are complete.
    const std::string pattern = m["output"];
    const int w = m.value("width", 0), h = m.value("height", 0);
    const std::vector<std::string> channels = m.value("channels", std::vector<std::string>{});
    std::vector<int> done, broken, missing_failed, waiting;
    std::map<std::string, int> task_counts;
    int requeued = 0;
    bool active = false;
    const auto& chunk_list = m["tasks"];
    for (size_t i = 0; i < chunk_list.size(); ++i) {
      std::string why;
      std::vector<int> frames = parse_frame_list(chunk_list[i].get<std::string>(), why).value_or(std::vector<int>{});
      auto t = tasks.find(int(i));
      const std::string state = t == tasks.end() ? (sc == 0 ? "UNKNOWN" : "FORGOTTEN") : t->second.state;
      ++task_counts[state];
      if (t != tasks.end() && t->second.restarts > 0) ++requeued;
      const bool running = state == "PENDING" || state == "RUNNING" || state == "REQUEUED" || state == "CONFIGURING" ||
                           state == "COMPLETING" || state == "SUSPENDED";
      active = active || running;
      for (int f : frames) {
        const std::string exr = frame_path(pattern, f);
        std::error_code ec;
        if (fs::exists(exr, ec)) {
          if (exr_frame_problem(exr, w, h, channels).empty())
            done.push_back(f);
          else
            broken.push_back(f);
        } else {
          (running ? waiting : missing_failed).push_back(f);
        }
      }
    }
    const size_t total = done.size() + broken.size() + missing_failed.size() + waiting.size();
    std::printf("job %s: %s, frames %s in %zu tasks\n", cmd.job.c_str(), m.value("shot", std::string("?")).c_str(),
                m.value("frames", std::string("?")).c_str(), chunk_list.size());
    std::printf("frames: %zu of %zu done", done.size(), total);
    if (!waiting.empty())
      std::printf(", %zu pending or rendering (%s)", waiting.size(), format_frame_list(waiting).c_str());
    if (!missing_failed.empty())
      std::printf(", %zu missing (%s)", missing_failed.size(), format_frame_list(missing_failed).c_str());
    if (!broken.empty()) std::printf(", %zu broken (%s)", broken.size(), format_frame_list(broken).c_str());
    std::printf("\ntasks:");
    for (const auto& [state, n] : task_counts) std::printf(" %d %s", n, state.c_str());
    if (requeued) std::printf(", %d requeued", requeued);
    std::printf("\n");
    if (m.contains("finish_job")) {
      std::string fo, fe;
      std::string state = "unknown to Slurm";
      if (run_capture({"scontrol", "-o", "show", "job", m["finish_job"].get<std::string>()}, fo, fe) == 0) {
        auto f = fields_of(fo);
        if (f.count("JobState"))
          state = f["JobState"] + (f.count("Reason") && f["Reason"] != "None" ? " (" + f["Reason"] + ")" : "");
      }
      std::printf("finishing job %s: %s; contact sheet %s\n", m["finish_job"].get<std::string>().c_str(), state.c_str(),
                  m.value("contact_sheet", std::string("?")).c_str());
    }
    if (sc != 0) std::printf("(Slurm no longer lists job %s: frames from disk only)\n", cmd.job.c_str());
    if (done.size() == total) return kExitOk;
    return active ? 3 : kExitRenderFailure;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dermis farm: %s\n", e.what());
    return kExitRenderFailure;
  }
}

}  // namespace dermis
