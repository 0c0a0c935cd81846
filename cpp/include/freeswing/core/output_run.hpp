#pragma once
// An output directory written as one unit (a "run"): the one mechanism behind `freeswing treat`,
// `freeswing demo`, `freeswing compare` and the app `freeswing-treat`.
//
//   OutputRun run(target, "freeswing-treat");   // refuses a target that is a file, or a
//                                                // non-empty folder that is not a run
//   run.write("summary.json", text);            // or write anything under run.staging()
//   run.set_scenario(path);                     // recorded in the manifest
//   run.commit();                               // manifest.json, then the swap
//
// Files are written into a staging folder beside the target (<parent>/.<name>.staging-<pid>-<n>).
// commit() writes manifest.json there (every file with its size and sha256, the scenario, the
// tool and the version) and swaps the staging folder into place: one atomic rename when the
// target does not exist, else an atomic exchange of the two folders (renameat2 RENAME_EXCHANGE;
// where the file system lacks it, two renames, and a run interrupted between them is restored by
// the next OutputRun on that target), after which the previous run is deleted. So after a kill at
// any moment the target holds the previous complete run or the new one, never a mix, and files
// of an older run (say a task's trajectory that the new run no longer has) do not survive.
// Without commit() (an exception, or the process killed) the staging folder is deleted — by the
// destructor, or by the next OutputRun on the same target if the process died.
//
// A writer adds a file to the run by writing it anywhere under staging() (sub-folders allowed)
// before commit(); the manifest lists every regular file found there at commit time. To change
// an existing run (add a report to it), open it with amend = true: its files are copied into the
// staging folder first, and the previous run stays whole until the swap.
#include <string>
#include <vector>

namespace freeswing {

struct ManifestEntry {
  std::string name;    // path inside the run, '/'-separated
  long long size = 0;  // bytes
  std::string sha256;  // lower-case hex
};

class OutputRun {
 public:
  // `target`: the output folder. Throws InputError (naming `argname`) if it is an existing file,
  // or a non-empty folder without a manifest.json (not a previous run: it is never replaced), or
  // a previous run holding files its manifest does not list (a user's: never deleted), or if it
  // cannot be swapped in (read-only, not writable, a mount point). A symbolic link to a folder
  // is written through (the run replaces the folder it points to; the link stays).
  // amend = true: the new run starts as a copy of the previous one (a command that adds or
  // rewrites some files of an existing run, such as its report); the target must then be a run.
  OutputRun(const std::string& target, const std::string& tool, const std::string& argname = "--out",
            bool amend = false);
  ~OutputRun();  // not committed: the staging folder is deleted
  OutputRun(const OutputRun&) = delete;
  OutputRun& operator=(const OutputRun&) = delete;

  const std::string& target() const { return target_; }
  const std::string& staging() const { return staging_; }
  // Staging path of a file inside the run (its parent folders are created).
  std::string path(const std::string& name) const;
  // Writes `bytes` to the run's file `name` (whole or not at all).
  void write(const std::string& name, const std::string& bytes) const;
  // The scenario file the run treats: its path and sha256 go into the manifest.
  void set_scenario(const std::string& scenario_path);
  // Writes manifest.json and swaps the run into place. Returns the manifest's entries.
  std::vector<ManifestEntry> commit();
  // Deletes the staging folder now (also done by the destructor when not committed).
  void abort();
  bool committed() const { return committed_; }

 private:
  std::string target_, staging_, tool_, scenario_path_, scenario_sha256_;
  bool committed_ = false, open_ = false, amend_ = false;
};

// Lower-case hex SHA-256 of a file's bytes (OpenSSL); throws std::runtime_error if unreadable.
std::string sha256_file(const std::string& path);

// The library version ("0.1.0").
const char* freeswing_version();

}  // namespace freeswing
