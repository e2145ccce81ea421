// The MPI plug-in: the few MPI calls the evaluation backend (apps/mpi_backend.cpp) makes, built
// as a module that `habanero` loads only when mpirun started it. OpenMPI's libraries (libmpi,
// libopen-pal, libopen-rte, hwloc, libevent, libudev: 8 of the program's shared libraries) cost
// about 2 ms at every start otherwise, and irace starts one program per evaluation.
#include <mpi.h>

extern "C" {

void habanero_mpi_init(int* rank, int* size) {
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  MPI_Comm_size(MPI_COMM_WORLD, size);
}

void habanero_mpi_finalize() { MPI_Finalize(); }

void habanero_mpi_send(const void* data, int bytes, int destination, int tag) {
  MPI_Send(data, bytes, MPI_CHAR, destination, tag, MPI_COMM_WORLD);
}

// A message waiting from `source` (-1: any) with any tag, without blocking (`wait` 0) or
// blocking until one is there (`wait` 1): whether one is, its source, tag and size in bytes.
int habanero_mpi_probe(int source, int wait, int* from, int* tag, int* bytes) {
  MPI_Status status;
  int arrived = 1;
  const int any = source < 0 ? MPI_ANY_SOURCE : source;
  if (wait) {
    MPI_Probe(any, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
  } else {
    MPI_Iprobe(any, MPI_ANY_TAG, MPI_COMM_WORLD, &arrived, &status);
  }
  if (!arrived) return 0;
  *from = status.MPI_SOURCE;
  *tag = status.MPI_TAG;
  MPI_Get_count(&status, MPI_CHAR, bytes);
  return 1;
}

void habanero_mpi_receive(void* data, int bytes, int source, int tag) {
  MPI_Recv(data, bytes, MPI_CHAR, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
}

}  // extern "C"
