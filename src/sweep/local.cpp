// The local backend: one `caerl train` child process per run, as many at once as --jobs allows.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <pwd.h>
#include <set>
#include <signal.h>
#include <sstream>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "config/yaml_reader.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/read_file.h"
#include "core/strings.h"
#include "sweep/runner.h"
#include "train/run_lock.h"

namespace caerl::sweep {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// true when configs/<run>.yaml no longer holds the settings this sweep planned for the run
bool superseded(const std::string& root, const Run& r) {
  try {
    return plan_id(config::load_run_config(config_path(root, r), {})) != plan_id(r.config);
  } catch (const Error&) {
    return false;  // unreadable: the run's own failure says why
  }
}

// how a child ended, from waitpid's status: "signal 15", "exit 1"
std::string exit_text(int wstatus) {
  return WIFSIGNALED(wstatus) ? "signal " + std::to_string(WTERMSIG(wstatus))
                              : "exit " + std::to_string(WEXITSTATUS(wstatus));
}

}  // namespace

namespace {

// the last `n` lines of a file
std::string tail(const std::string& path, std::size_t n) {
  std::optional<std::string> text;
  try {
    text = read_file_if_exists(path, "", 64ull << 20);
  } catch (const Error& e) {
    return "  (" + std::string(e.what()) + ")\n";
  }
  if (!text) return "  (no " + path + ")\n";
  std::istringstream f(*text);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(f, line)) {
    lines.push_back(line);
    if (lines.size() > n) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += "  | " + l + "\n";
  return out;
}

struct Child {
  pid_t pid = -1;
};

pid_t spawn(const std::string& caerl, const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(caerl.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  CAERL_CHECK(fd >= 0, log, ": cannot open: ", std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw Error(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // its own process group: a terminal's Ctrl-C reaches the sweep alone, which then stops
    // every run with one SIGTERM (a second signal would kill a run before its checkpoint)
    ::setpgid(0, 0);
    // the run dies with its sweep: a SIGTERM when the sweep ends in any way (kill -9 included),
    // so it writes its checkpoint and stops instead of training on as an orphan (which a
    // re-run would find busy). The parent may have died before this line: then at once
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::raise(SIGTERM);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::execv(caerl.c_str(), argv.data());
    std::fprintf(stderr, "caerl sweep: cannot run %s: %s\n", caerl.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

}  // namespace

std::size_t next_to_start(const std::vector<std::size_t>& queue, const std::vector<std::int64_t>& cores_of,
                          std::size_t running, std::int64_t cores_used, const LocalOptions& o) {
  if (queue.empty() || (o.jobs > 0 && running >= static_cast<std::size_t>(o.jobs))) return queue.size();
  if (o.cores <= 0 || running == 0) return 0;
  for (std::size_t k = 0; k < queue.size(); ++k) {
    if (cores_used + cores_of[queue[k]] <= o.cores) return k;
  }
  return queue.size();
}

int run_local(const Sweep& s, const LocalOptions& o) {
  const std::size_t n = s.runs.size();
  std::error_code ec;
  fs::create_directories(fs::path(o.root) / "logs", ec);
  CAERL_CHECK(!ec, o.root, ": cannot create: ", ec.message());

  std::vector<RunStatus> st(n);
  std::vector<std::string> label(n);  // the local runner's own state: queued, failed (exit 1), ...
  std::vector<Child> child(n);
  std::vector<std::size_t> queue;
  int skipped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    st[i] = read_status(run_dir(o.root, s.runs[i]), s.runs[i].config.train.total_steps);
    if (st[i].state == "done") {
      label[i] = "done (before)";
      ++skipped;
    } else if (st[i].state == "running") {
      label[i] = "busy (other process)";
    } else {
      label[i] = st[i].step > 0 ? "queued (resumes)" : "queued";
      queue.push_back(i);
    }
  }
  std::string at_once = o.jobs > 0 ? std::to_string(o.jobs) + " at a time" : "";
  if (o.cores > 0)
    at_once += (at_once.empty() ? "" : ", ") + std::string("as many as ") + std::to_string(o.cores) + " cores hold";
  if (at_once.empty()) at_once = "all at once";
  std::printf("caerl sweep %s: %zu runs, %d done before, %zu to run, %s -> %s\n", s.file.c_str(), n, skipped,
              queue.size(), at_once.c_str(), o.root.c_str());

  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  auto clock_now = [] {
    const std::time_t now = std::time(nullptr);
    char when[16];
    std::strftime(when, sizeof when, "%H:%M:%S", std::localtime(&now));
    return std::string(when);
  };
  // on a terminal the table is redrawn in place; otherwise (a log file, a pipe) it is printed
  // every plain_refresh_s, and every state change is one line
  std::size_t drawn_lines = 0;
  auto draw = [&] {
    const std::string table = format_status_table(s, st, label);
    if (tty) {
      if (drawn_lines > 0) std::printf("\033[%zuA\033[J", drawn_lines);
      drawn_lines = static_cast<std::size_t>(std::count(table.begin(), table.end(), '\n'));
    } else {
      std::printf("-- %s\n", clock_now().c_str());
    }
    std::fputs(table.c_str(), stdout);
    std::fflush(stdout);
  };
  // messages between redraws go above the table
  auto say = [&](const std::string& msg) {
    if (tty && drawn_lines > 0) std::printf("\033[%zuA\033[J", drawn_lines);
    drawn_lines = 0;
    std::fputs(msg.c_str(), stdout);
    std::fflush(stdout);
  };
  std::vector<std::string> shown(n);
  auto shown_state = [&](std::size_t i) { return label[i].empty() ? st[i].state : label[i]; };
  for (std::size_t i = 0; i < n; ++i) shown[i] = shown_state(i);
  // true when some run's state changed; without a terminal each change is printed as a line
  auto note_changes = [&] {
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      const std::string now = shown_state(i);
      if (now == shown[i]) continue;
      shown[i] = now;
      any = true;
      if (!tty) {
        std::string line = clock_now() + " " + s.runs[i].name + ": " + now + " at step " + std::to_string(st[i].step) +
                           "/" + std::to_string(st[i].total_steps);
        if (st[i].last_eval_step >= 0) line += ", last eval " + format_fixed(st[i].last_eval_return, 1);
        std::printf("%s\n", line.c_str());
      }
    }
    std::fflush(stdout);
    return any;
  };

  std::size_t running = 0;
  std::int64_t cores_used = 0;
  std::vector<std::int64_t> cores_of(n);
  for (std::size_t i = 0; i < n; ++i) cores_of[i] = config::cores_per_run(s.runs[i].config);
  int failed = 0, interrupted = 0, seen_interrupts = 0;
  // runs another process is training (found busy): they take places of --jobs like our own, and
  // are looked at again each round (when one ends, its place is free)
  const auto busy_elsewhere = [&] {
    std::size_t b = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (child[i].pid > 0 || label[i] != "busy (other process)") continue;
      st[i] = read_status(run_dir(o.root, s.runs[i]), s.runs[i].config.train.total_steps);
      if (st[i].state == "running") {
        ++b;
      } else {
        label[i] = st[i].state == "done" ? "done (other process)" : "left by another process (" + st[i].state + ")";
      }
    }
    return b;
  };
  auto last_table = Clock::now();
  draw();
  for (;;) {
    const int interrupts = o.interrupts ? o.interrupts->load() : 0;
    if (interrupts > seen_interrupts) {
      seen_interrupts = interrupts;
      const int sig = interrupts >= 2 ? SIGKILL : SIGTERM;
      for (std::size_t i = 0; i < n; ++i) {
        if (child[i].pid > 0) ::kill(child[i].pid, sig);
      }
      for (std::size_t i : queue) label[i] = "not started";
      queue.clear();
      say(interrupts >= 2 ? "caerl sweep: second interrupt: killing the runs (they resume from their last checkpoint)\n"
                          : "caerl sweep: stopping: every running run writes a checkpoint (Ctrl-C again to kill)\n");
    }
    const std::size_t others = busy_elsewhere();
    for (;;) {
      const std::size_t k = next_to_start(queue, cores_of, running + others, cores_used, o);
      if (k == queue.size()) break;
      const std::size_t i = queue[k];
      queue.erase(queue.begin() + static_cast<std::ptrdiff_t>(k));
      const Run& r = s.runs[i];
      child[i].pid =
          spawn(o.caerl,
                {"train", config_path(o.root, r), "--out", run_dir(o.root, r), "--quiet", "--plan", plan_id(r.config)},
                log_path(o.root, r));
      label[i] = "";
      ++running;
      cores_used += cores_of[i];
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (child[i].pid <= 0) continue;
      int wstatus = 0;
      const pid_t w = ::waitpid(child[i].pid, &wstatus, WNOHANG);
      if (w == 0) continue;
      child[i].pid = -1;
      --running;
      cores_used -= cores_of[i];
      st[i] = read_status(run_dir(o.root, s.runs[i]), s.runs[i].config.train.total_steps);
      const bool ok = WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0 && st[i].state == "done";
      if (ok) {
        label[i] = "done";
      } else if (st[i].state == "interrupted" || (seen_interrupts > 0 && st[i].state != "failed")) {
        label[i] = "interrupted";
        ++interrupted;
        if (st[i].state != "interrupted") {
          // stopped, but not by its own checkpoint-and-exit (a signal, a crash): it resumes from
          // its previous checkpoint; say how it ended, with its log
          const std::string how = exit_text(wstatus);
          label[i] = "interrupted (" + how + ", no checkpoint)";
          say("caerl sweep: run " + s.runs[i].name + " ended by " + how +
              " before writing its interrupt checkpoint; it resumes from its previous one. Last lines of " +
              log_path(o.root, s.runs[i]) + ":\n" + tail(log_path(o.root, s.runs[i]), 12));
        }
      } else if (st[i].state == "running") {
        // another process took the run directory between the look at its status and the start
        // (a second sweep, a hand-started resume): the run is theirs, not a failure
        label[i] = "busy (other process)";
      } else if (superseded(o.root, s.runs[i])) {
        // its config was re-planned by another invocation (caerl train --plan refused it): that
        // invocation runs it
        label[i] = "superseded (re-planned by another invocation)";
      } else {
        ++failed;
        const std::string why = exit_text(wstatus);
        label[i] = "FAILED (" + why + ")";
        say("caerl sweep: run " + s.runs[i].name + " failed (" + why + "); the other runs go on. Last lines of " +
            log_path(o.root, s.runs[i]) + ":\n" + tail(log_path(o.root, s.runs[i]), 12) +
            (fs::exists(run_dir(o.root, s.runs[i]) + "/log.txt")
                 ? "  full log: " + run_dir(o.root, s.runs[i]) + "/log.txt\n"
                 : std::string()));
      }
    }
    if (running == 0 && queue.empty()) break;
    for (std::size_t i = 0; i < n; ++i) {
      if (child[i].pid <= 0) continue;
      const RunStatus now = read_status(run_dir(o.root, s.runs[i]), s.runs[i].config.train.total_steps);
      st[i] = now;
      if (st[i].state == "pending")
        label[i] = "starting";
      else if (label[i] == "starting")
        label[i] = "";
    }
    const bool changed = note_changes();
    const double since_table = std::chrono::duration<double>(Clock::now() - last_table).count();
    if ((tty && (changed || since_table >= o.refresh_s)) || (!tty && since_table >= o.plain_refresh_s)) {
      draw();
      last_table = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(tty ? o.refresh_s : 0.5));
  }
  note_changes();
  draw();
  int done = 0;
  for (std::size_t i = 0; i < n; ++i) done += st[i].state == "done";
  std::printf("caerl sweep: %d/%zu runs done, %d failed, %d interrupted\n", done, n, failed, interrupted);
  if (seen_interrupts > 0 || interrupted > 0) {
    std::printf("caerl sweep: re-run the same command to resume the unfinished runs\n");
    return 130;
  }
  if (failed > 0) return 1;
  if (done < static_cast<int>(n)) {
    // nothing failed here, but not every run is done: others hold them, or left them unfinished
    std::printf(
        "caerl sweep: %zu run(s) not done (held or left unfinished by other processes, or re-planned); "
        "re-run the same command once they are free\n",
        n - static_cast<std::size_t>(done));
    return 3;
  }
  return 0;
}

}  // namespace caerl::sweep
