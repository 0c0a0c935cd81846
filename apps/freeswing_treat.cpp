// freeswing-treat SCENARIO --out DIR — the whole failure treatment without Python (figures
// aside): the same pipeline as `freeswing treat`, deterministic for the scenario's seed.
//
// Writes DIR/summary.json, DIR/*.csv and DIR/manifest.json as one unit (OutputRun: staged beside
// DIR and swapped into place, so DIR holds the previous complete run or this one) and prints one
// status line on stdout: a JSON object with "status", "exit_code" and the key numbers.
// Exit codes: 0 done, 2 bad input (the message names the file and field; found before any work),
// 3 infeasible (no lock angle, no path), 1 internal error, 130 interrupted (SIGINT or SIGTERM:
// the status line is printed, the staging folder removed, DIR keeps its previous run).
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/json_writer.hpp"
#include "freeswing/core/output_run.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/pipeline/treatment_report.hpp"

using namespace freeswing;

namespace {

void status_line(const std::string& status, int code, const std::string& message,
                 const TreatmentResult* r);

int usage(const char* msg) {
  if (msg) std::fprintf(stderr, "freeswing-treat: error: %s\n", msg);
  std::fprintf(stderr,
               "usage: freeswing-treat SCENARIO.yaml --out DIR [--choose nearest|ikpi] [--memory-cap-mb MB] "
               "[--quiet]\n");
  if (msg) status_line("bad-input", 2, msg, nullptr);
  return 2;
}

// SIGINT and SIGTERM are blocked in every thread (OpenMP's too: they inherit the mask) and taken
// by one thread with sigwait(), which may do what a signal handler may not: remove the staging
// folder, print the status line, and end the process with 130.
std::mutex g_staging_mu;
std::string g_staging;  // the open run's staging folder ("" if none)
bool g_written = false;  // the run is in place

void set_staging(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_staging_mu);
  g_staging = path;
}

void start_signal_thread() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set]() {
    int sig = 0;
    while (sigwait(&set, &sig) != 0) {
    }
    {
      std::lock_guard<std::mutex> lock(g_staging_mu);
      std::error_code ec;
      if (!g_staging.empty()) std::filesystem::remove_all(g_staging, ec);
      const std::string name = sig == SIGINT ? "SIGINT" : "SIGTERM";
      std::fprintf(stderr, "freeswing-treat: interrupted (%s)\n", name.c_str());
      status_line("interrupted", 130,
                  "interrupted by " + name +
                      (g_written ? "; the run was written" : "; the output folder keeps its previous run"),
                  nullptr);
      std::fflush(stderr);
      std::fflush(stdout);
      _exit(130);
    }
  }).detach();
}

void status_line(const std::string& status, int code, const std::string& message,
                 const TreatmentResult* r) {
  JsonWriter j;
  j.begin_object().field("tool", "freeswing-treat").field("status", status).field("exit_code", code);
  j.field("message", message);
  if (r && r->lock.ok) {
    j.field("best_angle_deg", grid_deg(r->lock, r->lock.best_angle));
    j.field("passive_final_deg", r->adjustment.passive.passive_final * kDegPerRad);
    j.field("ee_position_error_m", r->adjustment.ee_position_error);
    j.field("healthy_max_ee_excursion_m", r->adjustment.healthy.max_ee_excursion);
    for (const auto& T : r->tasks)
      if (T.name == r->tasks.front().name) j.field("path_found", T.main.found).field("min_ikpi", T.main.min_ikpi);
  }
  j.end_object();
  std::cout << j.str() << std::endl;
}

}  // namespace

int main(int argc, char** argv) {
  start_signal_thread();
  std::string scenario_path, out_dir, choose;
  bool quiet = false;
  double memory_cap_mb = 0;  // 0: the default budget
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out") {
      if (++i >= argc) return usage("--out needs a folder");
      out_dir = argv[i];
    } else if (a == "--choose") {
      if (++i >= argc) return usage("--choose needs nearest or ikpi");
      choose = argv[i];
      if (choose != "nearest" && choose != "ikpi") return usage("--choose: expected nearest or ikpi");
    } else if (a == "--memory-cap-mb") {
      if (++i >= argc) return usage("--memory-cap-mb needs a number of MiB");
      char* end = nullptr;
      memory_cap_mb = std::strtod(argv[i], &end);
      if (!end || *end || !(memory_cap_mb > 0) || !std::isfinite(memory_cap_mb))
        return usage("--memory-cap-mb: expected a positive number of MiB");
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "-h" || a == "--help") {
      usage(nullptr);
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      return usage(("unknown option " + a).c_str());
    } else if (scenario_path.empty()) {
      scenario_path = a;
    } else {
      return usage("more than one scenario given");
    }
  }
  if (scenario_path.empty()) return usage("no scenario file given");
  if (out_dir.empty()) return usage("--out DIR is required");
  try {
    const Scenario s = load_scenario(scenario_path, FREESWING_DATA_DIR);
    TreatmentOptions opt;
    opt.choose = choose;
    if (memory_cap_mb > 0) opt.memory_budget_bytes = caps::memory_budget(memory_cap_mb * (1 << 20), "--memory-cap-mb");
    OutputRun run(out_dir, "freeswing-treat");  // refuses a file or a foreign folder before any work
    set_staging(run.staging());
    run.set_scenario(scenario_path);
    if (!quiet)
      opt.progress = [last = std::string()](const char* stage, double) mutable {
        if (stage != last) std::fprintf(stderr, "freeswing-treat: %s\n", stage), last = stage;
      };
    const TreatmentResult r = treat(s, opt);
    const Robot robot = Robot::from_file(s.robot_path, s.robot_chain);
    try {
      run.write("summary.json", treatment_summary_json(s, r) + "\n");
      for (const auto& f : treatment_series_csv(robot, r)) run.write(f.name, f.text);
      {
        // The swap is not interrupted half way: the signal thread waits for it.
        std::lock_guard<std::mutex> lock(g_staging_mu);
        run.commit();
        g_staging.clear();
        g_written = true;
      }
    } catch (const std::exception& e) {
      status_line("error", 1, std::string("cannot write the run to ") + out_dir + ": " + e.what(), &r);
      return 1;
    }
    status_line(r.status == 0 ? "done" : "infeasible", r.status, r.message, &r);
    return r.status;
  } catch (const InputError& e) {
    std::fprintf(stderr, "freeswing-treat: error: %s\n", e.what());
    status_line("bad-input", 2, e.what(), nullptr);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "freeswing-treat: internal error: %s\n", escape_invalid_utf8(e.what()).c_str());
    status_line("error", 1, e.what(), nullptr);
    return 1;
  } catch (...) {
    std::fprintf(stderr, "freeswing-treat: internal error\n");
    status_line("error", 1, "internal error", nullptr);
    return 1;
  }
}
