#include "apps/mpi_backend.h"

#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <thread>
#include <cstring>

#include "core/error.h"

namespace habanero::app {

namespace {
enum Tag { kTask = 1, kResult = 2, kStop = 3, kFailure = 4 };
}  // namespace

bool launched_by_mpirun() {
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  return size && std::atoi(size) > 1;
}

MpiSession::MpiSession() {
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (rank_ == 0) release_workers();
  MPI_Finalize();
}

void MpiSession::release_workers() {
  if (released_ || rank_ != 0) return;
  released_ = true;
  for (int w = 1; w < size_; ++w) MPI_Send(nullptr, 0, MPI_CHAR, w, kStop, MPI_COMM_WORLD);
}

std::vector<double> MpiSession::evaluate(const std::vector<MpiTask>& tasks) {
  const auto values = evaluate_values(tasks);
  std::vector<double> costs(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) costs[i] = values[i].at(0);
  return costs;
}

std::vector<std::vector<double>> MpiSession::evaluate_values(const std::vector<MpiTask>& tasks) {
  if (size_ < 2) throw core::UsageError("MPI: no worker rank (run with mpirun -np 2 or more)");
  std::vector<std::vector<double>> costs(tasks.size());
  std::size_t next = 0, pending = 0;
  auto send = [&](int worker) {
    // Message: index (8 bytes), seed (8 bytes), FSM string.
    const auto& t = tasks[next];
    std::string buffer(16 + t.fsm.size(), '\0');
    const std::uint64_t index = next;
    std::memcpy(buffer.data(), &index, 8);
    std::memcpy(buffer.data() + 8, &t.seed, 8);
    std::memcpy(buffer.data() + 16, t.fsm.data(), t.fsm.size());
    MPI_Send(buffer.data(), static_cast<int>(buffer.size()), MPI_CHAR, worker, kTask,
             MPI_COMM_WORLD);
    ++next;
    ++pending;
  };
  for (int w = 1; w < size_ && next < tasks.size(); ++w) send(w);
  std::string failure;
  while (pending > 0) {
    MPI_Status status;
    // Poll with short sleeps rather than MPI_Probe: OpenMPI's blocking calls spin, and a
    // spinning rank 0 took a core from the workers (2 workers on 2 cores ran at 72 % efficiency).
    int arrived = 0;
    while (true) {
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &arrived, &status);
      if (arrived) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    int bytes = 0;
    MPI_Get_count(&status, MPI_CHAR, &bytes);
    std::string message(static_cast<std::size_t>(bytes), '\0');
    MPI_Recv(message.data(), bytes, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    --pending;
    if (status.MPI_TAG == kFailure) {
      failure = message;
    } else {
      // Reply: index (8 bytes), then the answer's numbers (8 bytes each).
      std::uint64_t index = 0;
      std::memcpy(&index, message.data(), 8);
      std::vector<double> answer((message.size() - 8) / 8);
      if (!answer.empty()) std::memcpy(answer.data(), message.data() + 8, 8 * answer.size());
      costs[index] = std::move(answer);
    }
    if (failure.empty() && next < tasks.size()) send(status.MPI_SOURCE);
  }
  if (!failure.empty()) throw core::UsageError("MPI worker: " + failure);
  return costs;
}

void MpiSession::serve(const std::function<double(const MpiTask&)>& run) {
  serve_values([&](const MpiTask& t) { return std::vector<double>{run(t)}; });
}

void MpiSession::serve_values(const std::function<std::vector<double>(const MpiTask&)>& run) {
  while (true) {
    MPI_Status status;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    int bytes = 0;
    MPI_Get_count(&status, MPI_CHAR, &bytes);
    std::string message(static_cast<std::size_t>(bytes), '\0');
    MPI_Recv(message.data(), bytes, MPI_CHAR, 0, status.MPI_TAG, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    if (status.MPI_TAG == kStop) return;
    MpiTask t;
    std::uint64_t index = 0;
    std::memcpy(&index, message.data(), 8);
    std::memcpy(&t.seed, message.data() + 8, 8);
    t.fsm = message.substr(16);
    try {
      const std::vector<double> answer = run(t);
      std::string reply(8 + 8 * answer.size(), '\0');
      std::memcpy(reply.data(), &index, 8);
      if (!answer.empty()) std::memcpy(reply.data() + 8, answer.data(), 8 * answer.size());
      MPI_Send(reply.data(), static_cast<int>(reply.size()), MPI_CHAR, 0, kResult, MPI_COMM_WORLD);
    } catch (const std::exception& e) {
      const std::string what = e.what();
      MPI_Send(what.data(), static_cast<int>(what.size()), MPI_CHAR, 0, kFailure,
               MPI_COMM_WORLD);
    }
  }
}

}  // namespace habanero::app
