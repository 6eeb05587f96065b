#include "sweep/engine.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "sweep/process.h"

namespace skein::sweep {
namespace fs = std::filesystem;

std::vector<std::string> run_command(const SweepSpec& spec, const RunKey& key,
                                     const fs::path& skein_exe, const fs::path& run_dir) {
  std::vector<std::string> a{skein_exe.string(), "run", spec.scenario.string()};
  const std::string& v = spec.variants.at(key.variant);
  if (!v.empty()) a.insert(a.end(), {"--variant", v});
  a.insert(a.end(), {"--seed", std::to_string(key.seed)});
  for (const auto& s : run_overrides(spec, key)) a.insert(a.end(), {"--set", s});
  a.insert(a.end(),
           {"--out", run_dir.string(), "--overwrite", "--quiet", "--no-render", "--threads", "1"});
  return a;
}

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// summary.json's verdict ("success"); a summary that cannot be read counts as not met
bool summary_success(const std::string& text) {
  try {
    const auto j = nlohmann::json::parse(text);
    return j.at("success").get<bool>();
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

}  // namespace

RunRecord execute_run(const SweepSpec& spec, const RunKey& key, const EngineOptions& options,
                      bool* interrupted) {
  RunRecord r;
  r.id = run_id(spec, key);
  r.index = key.index;
  r.variant = spec.variants.at(key.variant);
  r.grid = grid_points(spec).at(key.grid_point);
  r.seed = key.seed;
  const fs::path work = spec.out_dir / "work", dir = work / r.id, log = work / (r.id + ".log");
  fs::remove_all(dir);
  const ProcessResult p = run_process(run_command(spec, key, options.skein_exe, dir), log,
                                      spec.run_timeout_s, options.stop);
  r.elapsed_s = p.wall_s;
  *interrupted = p.end == ProcessResult::End::interrupted;
  switch (p.end) {
    case ProcessResult::End::exited:
      r.exit_code = p.code;
      if (p.code == 0 && fs::exists(dir / "summary.json")) {
        r.summary_json = read_text(dir / "summary.json");
        r.status = summary_success(r.summary_json) ? RunStatus::ok : RunStatus::criteria_not_met;
      } else {
        r.status = RunStatus::error;
        r.error = "skein run exited " + std::to_string(p.code) + ": " + tail_lines(log, 5);
      }
      break;
    case ProcessResult::End::signalled:
      r.status = RunStatus::crashed;
      r.exit_code = p.code;
      r.error = "killed by signal " + std::to_string(p.code) + ": " + tail_lines(log, 5);
      break;
    case ProcessResult::End::timed_out:
      r.status = RunStatus::timed_out;
      r.error =
          "still running after --run-timeout " + nlohmann::json(spec.run_timeout_s).dump() + " s";
      break;
    case ProcessResult::End::interrupted:
      r.status = RunStatus::error;
      r.error = "interrupted";
      break;
    case ProcessResult::End::spawn_failed:
      r.status = RunStatus::error;
      r.error = "could not start skein run: " + p.error;
      break;
  }
  const bool keep = !*interrupted && (spec.keep_runs == KeepRuns::all ||
                                      (spec.keep_runs == KeepRuns::failing && r.failing()));
  if (keep) {
    const fs::path kept = spec.out_dir / "kept" / r.id;
    fs::create_directories(kept.parent_path());
    fs::remove_all(kept);
    if (fs::exists(dir))
      fs::rename(dir, kept);
    else
      fs::create_directories(kept);
    if (fs::exists(log)) fs::rename(log, kept / "run.log");
  } else {
    fs::remove_all(dir);
    fs::remove(log);
  }
  return r;
}

std::string progress_line(int done, int total, int not_finished, double rate) {
  char eta[32] = "?";
  if (rate > 0 && done < total) {
    const long s = std::lround((total - done) / rate);
    if (s >= 3600)
      std::snprintf(eta, sizeof(eta), "%ldh%02ldm", s / 3600, (s / 60) % 60);
    else
      std::snprintf(eta, sizeof(eta), "%ldm%02lds", s / 60, s % 60);
  } else if (done >= total) {
    std::snprintf(eta, sizeof(eta), "0s");
  }
  char b[160];
  std::snprintf(b, sizeof(b), "[sweep] %d/%d runs (%d not finished), %.2f runs/s, ETA %s", done,
                total, not_finished, rate, eta);
  return b;
}

Progress::Progress(const EngineOptions& options, SweepOutcome* outcome)
    : options_(options), out_(outcome) {}

void Progress::say(const std::string& line) const {
  if (options_.quiet) return;
  if (options_.progress)
    options_.progress(line);
  else
    std::fprintf(stderr, "%s\n", line.c_str());
}

void Progress::announce_skipped(const SweepSpec& spec) const {
  if (out_->skipped > 0)
    say("[sweep] " + std::to_string(out_->skipped) + " of " + std::to_string(out_->total) +
        " runs already recorded in " + spec.out_dir.string() + ": skipped");
}

void Progress::record(const SweepSpec& spec, const RunRecord& r) {
  write_record(spec.out_dir, r);
  ++out_->ran;
  if (r.status != RunStatus::ok && r.status != RunStatus::criteria_not_met) ++out_->not_finished;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  if (t - last_print_s_ >= 1.0 || out_->skipped + out_->ran == out_->total) {
    last_print_s_ = t;
    say(progress_line(out_->skipped + out_->ran, out_->total, out_->not_finished, out_->ran / t));
  }
}

SweepOutcome run_local(const SweepSpec& spec, const EngineOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::vector<RunKey> runs = enumerate_runs(spec);
  const auto done_before = load_records(spec.out_dir);
  std::vector<RunKey> todo;
  for (const auto& k : runs)
    if (!done_before.count(run_id(spec, k))) todo.push_back(k);

  SweepOutcome out;
  out.total = static_cast<int>(runs.size());
  out.skipped = out.total - static_cast<int>(todo.size());
  std::mutex m;
  size_t next = 0;
  Progress progress(options, &out);
  progress.announce_skipped(spec);
  auto worker = [&] {
    for (;;) {
      RunKey key;
      {
        std::lock_guard<std::mutex> lock(m);
        if (next >= todo.size() || (options.stop && options.stop->load())) return;
        key = todo[next++];
      }
      bool interrupted = false;
      RunRecord r = execute_run(spec, key, options, &interrupted);
      std::lock_guard<std::mutex> lock(m);
      if (interrupted) {
        out.interrupted = true;
        continue;
      }
      progress.record(spec, r);
    }
  };
  std::vector<std::thread> pool;
  const int k = std::max(1, std::min<int>(spec.jobs, static_cast<int>(todo.size())));
  out.workers = k;
  for (int i = 0; i < k; ++i) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (options.stop && options.stop->load()) out.interrupted = true;
  std::error_code ec;
  fs::remove(spec.out_dir / "work", ec);  // only if empty: nothing of a finished sweep is there
  out.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace skein::sweep
