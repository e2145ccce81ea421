#pragma once
// The MPI evaluation backend: `mpirun -np N habanero design ...`. Rank 0 races; ranks 1..N-1
// simulate. A task is (index, instance seed, FSM string); the answer is (index, cost), so the
// race sees the same costs in the same order whatever the number of ranks.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace habanero::app {

/// True when the process was started by mpirun with more than one rank (OpenMPI's
/// environment), the only case in which MPI is initialised.
bool launched_by_mpirun();

struct MpiTask {
  std::uint64_t seed = 0;
  std::string fsm;
};

class MpiSession {
 public:
  MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  ~MpiSession();
  int rank() const { return rank_; }
  int size() const { return size_; }

  /// Rank 0: evaluates the tasks on the worker ranks, one task per idle worker at a time; costs
  /// in the tasks' order. A worker's error is rethrown here as UsageError with its message.
  std::vector<double> evaluate(const std::vector<MpiTask>& tasks);
  /// Rank 0: as evaluate(), for tasks whose answer is several numbers (serve_values()).
  std::vector<std::vector<double>> evaluate_values(const std::vector<MpiTask>& tasks);
  /// Rank 0: tells the workers to stop (also done by the destructor).
  void release_workers();
  /// Ranks > 0: serve tasks with `run` until rank 0 releases them.
  void serve(const std::function<double(const MpiTask&)>& run);
  /// Ranks > 0: as serve(), each answer several numbers.
  void serve_values(const std::function<std::vector<double>(const MpiTask&)>& run);

 private:
  int rank_ = 0;
  int size_ = 1;
  bool released_ = false;
};

}  // namespace habanero::app
