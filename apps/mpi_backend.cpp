#include "apps/mpi_backend.h"

#include <dlfcn.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

#include "apps/plugin.h"
#include "core/error.h"

namespace habanero::app {

namespace {

enum Tag { kTask = 1, kResult = 2, kStop = 3, kFailure = 4 };

// apps/mpi_plugin.cpp's functions.
struct Mpi {
  void (*init)(int*, int*) = nullptr;
  void (*finalize)() = nullptr;
  void (*send)(const void*, int, int, int) = nullptr;
  int (*probe)(int, int, int*, int*, int*) = nullptr;
  void (*receive)(void*, int, int, int) = nullptr;
};

// HABANERO_MPI_PLUGIN: the path CMake built the plug-in at (apps/plugin.h). Loaded with
// RTLD_GLOBAL: OpenMPI's own components resolve libmpi's symbols from the global scope.
const Mpi& mpi() {
  static std::once_flag once;
  static Mpi m;
  static std::string error;
  std::call_once(once, [] {
    void* handle =
        open_plugin("libhabanero_mpi.so", HABANERO_MPI_PLUGIN, RTLD_NOW | RTLD_GLOBAL, error);
    if (!handle) return;
    bind_plugin_function(handle, "habanero_mpi_init", m.init, error);
    bind_plugin_function(handle, "habanero_mpi_finalize", m.finalize, error);
    bind_plugin_function(handle, "habanero_mpi_send", m.send, error);
    bind_plugin_function(handle, "habanero_mpi_probe", m.probe, error);
    bind_plugin_function(handle, "habanero_mpi_receive", m.receive, error);
  });
  if (!m.init || !m.finalize || !m.send || !m.probe || !m.receive) {
    throw core::UsageError("cannot load the MPI plug-in (mpirun runs):" + error);
  }
  return m;
}

}  // namespace

bool launched_by_mpirun() {
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  return size && std::atoi(size) > 1;
}

MpiSession::MpiSession() { mpi().init(&rank_, &size_); }

MpiSession::~MpiSession() {
  if (rank_ == 0) release_workers();
  mpi().finalize();
}

void MpiSession::release_workers() {
  if (released_ || rank_ != 0) return;
  released_ = true;
  for (int w = 1; w < size_; ++w) mpi().send(nullptr, 0, w, kStop);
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
    mpi().send(buffer.data(), static_cast<int>(buffer.size()), worker, kTask);
    ++next;
    ++pending;
  };
  for (int w = 1; w < size_ && next < tasks.size(); ++w) send(w);
  std::string failure;
  while (pending > 0) {
    // Poll with short sleeps rather than MPI_Probe: OpenMPI's blocking calls spin, and a
    // spinning rank 0 took a core from the workers (2 workers on 2 cores ran at 72 % efficiency).
    int source = 0, tag = 0, bytes = 0;
    while (!mpi().probe(-1, 0, &source, &tag, &bytes)) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    std::string message(static_cast<std::size_t>(bytes), '\0');
    mpi().receive(message.data(), bytes, source, tag);
    --pending;
    if (tag == kFailure) {
      failure = message;
    } else {
      // Reply: index (8 bytes), then the answer's numbers (8 bytes each).
      std::uint64_t index = 0;
      std::memcpy(&index, message.data(), 8);
      std::vector<double> answer((message.size() - 8) / 8);
      if (!answer.empty()) std::memcpy(answer.data(), message.data() + 8, 8 * answer.size());
      costs[index] = std::move(answer);
    }
    if (failure.empty() && next < tasks.size()) send(source);
  }
  if (!failure.empty()) throw core::UsageError("MPI worker: " + failure);
  return costs;
}

void MpiSession::serve(const std::function<double(const MpiTask&)>& run) {
  serve_values([&](const MpiTask& t) { return std::vector<double>{run(t)}; });
}

void MpiSession::serve_values(const std::function<std::vector<double>(const MpiTask&)>& run) {
  while (true) {
    int source = 0, tag = 0, bytes = 0;
    mpi().probe(0, 1, &source, &tag, &bytes);
    std::string message(static_cast<std::size_t>(bytes), '\0');
    mpi().receive(message.data(), bytes, 0, tag);
    if (tag == kStop) return;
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
      mpi().send(reply.data(), static_cast<int>(reply.size()), 0, kResult);
    } catch (const std::exception& e) {
      const std::string what = e.what();
      mpi().send(what.data(), static_cast<int>(what.size()), 0, kFailure);
    }
  }
}

}  // namespace habanero::app
