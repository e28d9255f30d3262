#include "parking/capacity_runner.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <chrono>
#include <deque>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "core/child_process.hpp"
#include "core/input_error.hpp"
#include "parking/capacity_table.hpp"

namespace afada::parking {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

fs::path row_file(const fs::path& dir, std::size_t index) { return dir / "rows" / fmt::format("{}.csv", index); }

void write_whole(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp.string()));
  }
  fs::rename(tmp, file);
}

std::optional<CapacityRow> stored_row(const fs::path& dir, std::size_t index, const CapacityParams& p) {
  const fs::path file = row_file(dir, index);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  std::vector<CapacityRow> rows = parse_runs_csv(read_input_file(file, "finished run"), file.string(), p);
  if (rows.size() != 1 || rows[0].spec.index != index) return std::nullopt;
  return rows[0];
}

}  // namespace

ordered_json work_plan(const ordered_json& parameters, const Shard& shard) {
  return {{"parameters", parameters}, {"shard", {{"index", shard.index}, {"count", shard.count}}}};
}

void check_work_folder(const fs::path& dir, const ordered_json& plan) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw InputError("--work", 0, fmt::format("{} is not a folder", dir.string()));
  const fs::path file = dir / "plan.json";
  if (!fs::exists(file, ec)) {
    if (!fs::is_empty(dir, ec)) {
      throw InputError(
          "--work", 0,
          fmt::format("{} holds files but no plan.json: not the work folder of a capacity study", dir.string()));
    }
    return;
  }
  if (read_work_plan(dir) != plan) {
    throw InputError("--work", 0,
                     fmt::format("{} holds the finished runs of another study or shard (its plan.json differs): "
                                 "remove it, or give another --out or --work",
                                 dir.string()));
  }
}

void open_work_folder(const fs::path& dir, const ordered_json& plan) {
  fs::create_directories(dir / "rows");
  if (!fs::exists(dir / "plan.json")) write_whole(dir / "plan.json", plan.dump(2) + "\n");
}

ordered_json read_work_plan(const fs::path& dir) {
  const fs::path file = dir / "plan.json";
  try {
    return ordered_json::parse(read_input_file(file, "work folder's plan"));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file.string(), 0, fmt::format("not valid JSON: {}", e.what()));
  }
}

std::map<std::size_t, CapacityRow> finished_runs(const fs::path& dir, const CapacityParams& p) {
  std::map<std::size_t, CapacityRow> out;
  std::error_code ec;
  if (!fs::is_directory(dir / "rows", ec)) return out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir / "rows")) {
    if (e.path().extension() != ".csv") continue;  // a .tmp left by an interrupt
    for (CapacityRow& r : parse_runs_csv(read_input_file(e.path(), "finished run"), e.path().string(), p)) {
      out.emplace(r.spec.index, std::move(r));
    }
  }
  return out;
}

void store_run(const fs::path& dir, const CapacityRow& row, const CapacityParams& p) {
  write_whole(row_file(dir, row.spec.index), runs_csv({row}, p, true));
}

CapacityRow run_into_work(const CapacityParams& p, const std::vector<StudyLot>& lots, const CapacityRunSpec& t,
                          const fs::path& work, const CapacityWorldMaker& make_world) {
  CapacityRow r;
  {
    const ScratchDir scratch(work, fmt::format("run-{}-", t.index));
    r = run_capacity_run(lots[t.lot], t, p, scratch.path(), make_world);
  }
  store_run(work, r, p);
  return r;
}

namespace {

// The runs' progress and the first failure, reported after each run.
class Tally {
 public:
  Tally(const StudyRunner& runner, std::size_t total) : runner_(runner) { progress_.total = total; }
  void resumed(const CapacityRow& r) {
    ++progress_.resumed;
    count(r);
  }
  void start(std::size_t to_run) {
    to_run_ = to_run;
    start_ = std::chrono::steady_clock::now();
    report();
  }
  void done(const CapacityRow& r) {
    count(r);
    report();
  }
  void failed(std::string why) {
    ++progress_.errors;
    if (failure_.empty()) failure_ = std::move(why);
    report();
  }
  bool failing() const { return !failure_.empty(); }
  const std::string& failure() const { return failure_; }
  std::size_t finished() const { return progress_.done; }

 private:
  void count(const CapacityRow& r) {
    ++progress_.done;
    progress_.unbounded += r.growing || r.gridlocked ? 1 : 0;
  }
  // The time left at the pace of the runs this process ran.
  void report() {
    const std::size_t ran = progress_.done - progress_.resumed;
    if (ran > 0) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      progress_.left_s = elapsed / static_cast<double>(ran) * static_cast<double>(to_run_ - ran - progress_.errors);
    }
    if (runner_.progress) runner_.progress(progress_);
  }
  const StudyRunner& runner_;
  StudyProgress progress_;
  std::size_t to_run_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::string failure_;
};

// In this process, one after the other; the first failure stops the study.
void run_here(const CapacityParams& p, const std::vector<StudyLot>& lots, const std::deque<CapacityRunSpec>& todo,
              const fs::path& work, const StudyRunner& runner, Tally& tally) {
  for (const CapacityRunSpec& t : todo) {
    try {
      tally.done(run_into_work(p, lots, t, work, runner.make_world));
    } catch (const std::exception& e) {
      tally.failed(fmt::format("run {} failed: {}", t.index, e.what()));
      return;
    }
  }
}

// Up to runner.jobs worker processes at once, one run each; after a failure no new
// one starts, and those under way finish.
void run_in_workers(const CapacityParams& p, std::deque<CapacityRunSpec> todo, const fs::path& work,
                    const StudyRunner& runner, Tally& tally) {
  struct Live {
    CapacityRunSpec spec;
    std::unique_ptr<ChildProcess> child;
  };
  std::vector<Live> live;
  while (!todo.empty() || !live.empty()) {
    while (!tally.failing() && !todo.empty() && live.size() < runner.jobs) {
      ChildSpec spec;
      spec.argv = runner.worker_argv(todo.front().index);
      spec.program = "/proc/self/exe";
      live.push_back({todo.front(), std::make_unique<ChildProcess>(spec)});
      todo.pop_front();
    }
    if (live.empty()) break;
    bool ended = false;
    for (auto it = live.begin(); it != live.end();) {
      const std::optional<int> status = it->child->try_wait();
      if (!status) {
        ++it;
        continue;
      }
      ended = true;
      const std::optional<CapacityRow> row = stored_row(work, it->spec.index, p);  // as the worker stored it
      if (*status == 0 && row) {
        tally.done(*row);
      } else {
        tally.failed(fmt::format("run {} failed in its worker process ({}); see its message above", it->spec.index,
                                 *status > 128 ? std::string("killed") : fmt::format("exit {}", *status)));
      }
      it = live.erase(it);
    }
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

void run_study(const CapacityParams& p, const std::vector<StudyLot>& lots, const std::vector<CapacityRunSpec>& runs,
               const fs::path& work, const StudyRunner& runner) {
  const std::map<std::size_t, CapacityRow> finished = finished_runs(work, p);
  Tally tally(runner, runs.size());
  std::deque<CapacityRunSpec> todo;
  for (const CapacityRunSpec& t : runs) {
    const auto it = finished.find(t.index);
    if (it == finished.end()) {
      todo.push_back(t);
    } else {
      tally.resumed(it->second);
    }
  }
  tally.start(todo.size());
  if (runner.jobs <= 1) {
    run_here(p, lots, todo, work, runner, tally);
  } else {
    run_in_workers(p, std::move(todo), work, runner, tally);
  }
  if (tally.failing()) {
    throw std::runtime_error(
        fmt::format("{}; the {} finished runs are kept in {}: run the same command again to resume", tally.failure(),
                    tally.finished(), work.string()));
  }
}

}  // namespace afada::parking
